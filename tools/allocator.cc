// The `cellcal` binary's allocator: jemalloc (Debian's libjemalloc, linked into the binary only, not into
// the libraries), its memory backed by transparent huge pages. Every solve round, normal-equation pass and
// covariance allocates and frees arrays of hundreds of megabytes on a large cell; with 4 KiB pages each first
// touch is a page fault, which took 30 % of a large cell's time on these virtual machines (glibc's malloc
// does the same with GLIBC_TUNABLES=glibc.malloc.hugetlb=1, an environment setting a binary cannot make for
// itself). docs/performance.md §4 has the measurements. MALLOC_CONF in the environment still applies on top.
extern "C" {
// jemalloc reads this global at its initialisation (its documented configuration hook).
const char* malloc_conf = "thp:always,metadata_thp:auto";
}
