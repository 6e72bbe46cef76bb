# problems/: the cell model (frames, cameras, targets, observations), its typed index (CellProblem), the one
# projection function, the residuals and manifolds: Eigen, Ceres and glog, no OpenCV. The simulator and its
# renderer (simulation/) and the image files (images/) are libraries of their own on top of it.
add_library(cellcal_problems camera_model.cc geometry.cc kinematics.cc kinematic_identifiability.cc pose_jacobians.cc pose_values.cc targets.cc cell.cc cell_problem.cc residuals.cc reprojection_cost.cc manifolds.cc statistics.cc)
target_include_directories(cellcal_problems PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_problems PUBLIC Eigen3::Eigen Ceres::ceres glog::glog)

add_subdirectory(simulation)
add_subdirectory(images)
