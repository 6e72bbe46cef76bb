# tools/: the `cellcal` binary, one thin file per subcommand; command_line.cc generates each command's usage
# and --help from its flag list, flags.cc defines and binds the flags several commands share.
add_executable(cellcal main.cc command_line.cc flags.cc command_validate.cc command_simulate.cc command_solve.cc command_compare.cc command_montecarlo.cc command_baseline.cc command_intrinsics.cc command_detect.cc command_import_poses.cc command_render.cc command_bench.cc command_triangulate.cc command_ball_tracking.cc command_track.cc command_export.cc command_report.cc command_init.cc)
target_include_directories(cellcal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal PRIVATE cellcal_io cellcal_detect gflags)
if(NOT CELLCAL_SANITIZE)
  target_sources(cellcal PRIVATE allocator.cc)
  target_link_libraries(cellcal PRIVATE ${CELLCAL_JEMALLOC})
endif()
