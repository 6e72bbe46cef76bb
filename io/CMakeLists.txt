# io/: the dataset format (cell.yaml, snapshots.csv, observations.csv, truth.yaml), result files, image manifests,
# intrinsics files from OpenCV and ROS, target specs of the command line, and summaries for people and scripts;
# the workflows that read images and find targets in them (dataset detection, intrinsics from images, the ball
# in every frame, a new cell's skeleton), so io/ depends on detect/ as well as on solver/.
add_library(cellcal_io yaml_field.cc intrinsics_io.cc cell_reader.cc table_reader.cc dataset_io.cc dataset_writer.cc
                       frame_file.cc pose_file.cc image_manifest.cc image_source.cc atomic_file.cc target_spec.cc summary.cc result_io.cc localisation_io.cc export.cc report.cc
                       pose_import.cc baseline_io.cc render_dataset.cc ball_tracking_io.cc montecarlo_io.cc
                       solve_summary.cc dataset_detection.cc intrinsics_calibration.cc ball_images.cc cell_skeleton.cc
                       bench_case.cc version.cc)
target_include_directories(cellcal_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_io PUBLIC cellcal_solver cellcal_localise cellcal_detect cellcal_images yaml-cpp
                                         opencv_core opencv_imgproc nlohmann_json::nlohmann_json)

# The version string (io/version.h): the project's version, and the commit built, from a header io/version.cmake
# rewrites at every build when `git describe` changes.
add_custom_target(cellcal_git_describe
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_describe.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_describe.h)
add_dependencies(cellcal_io cellcal_git_describe)
target_include_directories(cellcal_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
set_source_files_properties(version.cc PROPERTIES COMPILE_DEFINITIONS "CELLCAL_VERSION=\"${PROJECT_VERSION}\"")
