# solver/localise/: the localisation from calibrated cameras (docs/localisation.md): triangulation with its
# covariance, the trajectory smoother, the cameras' clock offsets, and the ball-tracking scenario with its Monte
# Carlo study. It uses the cell model, the projection and the statistics of problems/, not the bundle-adjustment
# engine.
add_library(cellcal_localise triangulation.cc trajectory_smoother.cc time_offset.cc ball_tracking.cc track.cc)
target_include_directories(cellcal_localise PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_localise PUBLIC cellcal_problems)
