# problems/: the cell model (frames, cameras, targets, observations), its typed index (CellProblem), the one
# projection function, the residuals and manifolds, and the scenario simulator that makes synthetic ground truth
# with the renderer of its images.
add_library(cellcal_problems camera_model.cc geometry.cc pose_values.cc targets.cc cell.cc cell_problem.cc residuals.cc reprojection_cost.cc manifolds.cc scene.cc
                             scenarios.cc simulator.cc render.cc)
target_include_directories(cellcal_problems PUBLIC ${PROJECT_SOURCE_DIR})
# OpenCV's aruco, imgproc and calib3d draw and undistort the rendered images (no image codecs here).
target_link_libraries(cellcal_problems PUBLIC Eigen3::Eigen Ceres::ceres glog::glog opencv_core opencv_imgproc
                                              opencv_calib3d opencv_aruco)
