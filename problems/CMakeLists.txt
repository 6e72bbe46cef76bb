# problems/: the cell model (frames, cameras, targets, observations), its typed index (CellProblem), the one
# projection function, the residuals and manifolds, and the scenario simulator that makes synthetic ground truth
# with the renderer of its images.
add_library(cellcal_problems camera_model.cc geometry.cc pose_values.cc targets.cc cell.cc cell_problem.cc residuals.cc reprojection_cost.cc manifolds.cc scene.cc
                             scenarios.cc simulator.cc render.cc image_codecs.cc)
target_include_directories(cellcal_problems PUBLIC ${PROJECT_SOURCE_DIR})
# OpenCV's aruco, imgproc and calib3d draw and undistort the rendered images (no image codecs here).
target_link_libraries(cellcal_problems PUBLIC Eigen3::Eigen Ceres::ceres glog::glog opencv_core opencv_imgproc
                                              opencv_calib3d opencv_aruco)
# OpenCV's imgcodecs and videoio (GDAL, poppler, HDF5, FFmpeg behind them) only in a module opened on the first image
# read or written (image_codecs.h), so that commands without images start without them.
add_library(cellcal_image_codecs MODULE image_codecs_module.cc)
target_link_libraries(cellcal_image_codecs PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
add_dependencies(cellcal_problems cellcal_image_codecs)
target_compile_definitions(cellcal_problems PRIVATE CELLCAL_CODECS_MODULE="$<TARGET_FILE:cellcal_image_codecs>")
target_link_libraries(cellcal_problems PUBLIC ${CMAKE_DL_LIBS})
