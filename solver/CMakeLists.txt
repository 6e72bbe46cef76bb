# solver/: building and evaluating problems over the cell model (later: the Ceres problem, covariance, baseline).
add_library(cellcal_solver frame_poses.cc)
target_include_directories(cellcal_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_solver PUBLIC cellcal_problems)
