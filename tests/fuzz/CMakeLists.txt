# tests/fuzz/: libFuzzer harnesses, one per reader (CELLCAL_FUZZ=ON, clang only). Every harness links the
# fuzzer's main; run them with tests/fuzz/run.sh, which seeds each from the bundled datasets and the corpus
# folder tests/fuzz/corpus/NAME (crashes found earlier, kept as regression inputs).
foreach(name cell_yaml snapshots_csv observations_csv pose_file intrinsics_file frame_file image_manifest)
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE cellcal_io)
  target_compile_definitions(fuzz_${name} PRIVATE CELLCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
