# problems/simulation/: the scenario simulator (synthetic ground truth as plain data) and the renderer of its
# images. OpenCV's aruco, imgproc and calib3d draw and undistort the rendered images; no OpenCV type is in
# its headers, so the link is private (no image codecs here).
add_library(cellcal_simulation scene.cc scenarios.cc simulator.cc render.cc)
target_include_directories(cellcal_simulation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_simulation PUBLIC cellcal_problems PRIVATE opencv_core opencv_imgproc opencv_calib3d
                                                                         opencv_aruco)
