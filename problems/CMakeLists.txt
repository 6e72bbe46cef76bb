# problems/: the cell model (frames, cameras, targets, observations), the one projection function, and the
# scenario simulator that makes synthetic ground truth. Depends on Eigen only.
add_library(cellcal_problems geometry.cc targets.cc cell.cc simulator.cc)
target_include_directories(cellcal_problems PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_problems PUBLIC Eigen3::Eigen)
