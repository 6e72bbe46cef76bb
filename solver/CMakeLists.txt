# solver/: building and solving the joint bundle adjustment over the cell model: automatic initialisation, gauge
# and solvability checks, the Ceres problem, outlier rejection, frame lookups and reprojection statistics.
add_library(cellcal_solver initialize.cc conventions.cc cross_validation.cc verdict.cc coverage.cc gauge.cc problem_builder.cc bundle_adjustment.cc solve_options.cc solve_once.cc solve_stages.cc solve_state.cc robust_start.cc learn_noise.cc result_statistics.cc parameter_table.cc noise_groups.cc residual_family.cc families/families.cc families/intrinsics.cc families/reprojection.cc families/pose_priors.cc families/robot_pose_prior.cc families/marker_placement_prior.cc families/view_effect.cc families/clock_offset.cc families/kinematics.cc residual_structure.cc clock_offsets.cc model_residuals.cc compare.cc covariance.cc normal_equations.cc normal_equations_step.cc drop_influence.cc model_check.cc target_scale.cc view_choice.cc held_out_choice.cc noise.cc variance_components.cc observability.cc propagation.cc closed_form.cc chessboard_order.cc montecarlo.cc baseline.cc intrinsic_calibration.cc intrinsics_start.cc
                           covariance_scaling.cc solve_cell.cc subsample.cc)
target_include_directories(cellcal_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cellcal_solver PUBLIC cellcal_problems cellcal_simulation Ceres::ceres opencv_calib3d opencv_core)
target_link_libraries(cellcal_solver PRIVATE LAPACK::LAPACK)

add_subdirectory(localise)
