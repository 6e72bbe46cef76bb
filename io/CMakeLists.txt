# io/: the dataset format (cell.yaml, snapshots.csv, observations.csv, truth.yaml), intrinsics files from
# OpenCV and ROS, and summaries for people and scripts.
add_library(cellcal_io yaml_field.cc intrinsics_io.cc dataset_io.cc summary.cc result_io.cc detection.cc render.cc)
target_include_directories(cellcal_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_io PUBLIC cellcal_solver yaml-cpp opencv_core opencv_imgcodecs opencv_imgproc opencv_calib3d opencv_aruco nlohmann_json::nlohmann_json)
