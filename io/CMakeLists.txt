# io/: the dataset format (cell.yaml, snapshots.csv, observations.csv, truth.yaml), result files, image manifests,
# intrinsics files from OpenCV and ROS, target specs of the command line, and summaries for people and scripts.
add_library(cellcal_io yaml_field.cc intrinsics_io.cc cell_reader.cc table_reader.cc dataset_io.cc dataset_writer.cc
                       frame_file.cc pose_file.cc image_manifest.cc image_source.cc atomic_file.cc target_spec.cc summary.cc result_io.cc localisation_io.cc export.cc report.cc)
target_include_directories(cellcal_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_io PUBLIC cellcal_solver cellcal_localise cellcal_images yaml-cpp opencv_core
                                         opencv_imgproc nlohmann_json::nlohmann_json)
