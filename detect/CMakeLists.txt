# detect/: finding targets in images (markers, marker grids, ChArUco boards, chessboards, circle grids), one path
# for every command. Depends on problems/ and OpenCV.
add_library(cellcal_detect detection.cc marker_corners.cc rendered.cc ball.cc)
target_include_directories(cellcal_detect PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_detect PUBLIC cellcal_problems cellcal_simulation cellcal_images opencv_core
                                            opencv_imgproc opencv_calib3d opencv_aruco)
