//! The integration tests in one crate (one test binary): a module per
//! behaviour, named for what it proves, and `support` for the fixtures they
//! share. One binary links Rapier, resvg and the replay's page once, and its
//! tests share the cores instead of running binary after binary.
//!
//! Why this binary: it is the suite's shared process, for every test that
//! can share one. The only other test binaries are two external harnesses,
//! `tests/replay_opens_in_browser.rs` (headless Chromium) and
//! `tests/slurm_array_runs_the_readme_recipe.rs` (a Slurm cluster); each
//! says at its top why it runs alone. There are at most five.
//!
//! New tests: into the module of the behaviour they prove, or into a new
//! `tests/it/<behaviour>.rs` with its `mod` line below (in order), using
//! `crate::support` for the arm, the binary (`support::dynimp()`), the
//! repository's files (`support::repo()`) and temporary paths. Everything
//! here shares one process: no `std::env::set_var`, no global thread pool
//! set up, no signal handler, and temporary names unique across modules.
//! A flat `tests/<name>.rs` is a binary of its own: fold it in here
//! (`git mv` it into `tests/it/`, add its `mod` line, use `support`).
//!
//! One module: `cargo test --release --test it MODULE::`.

mod support;

mod bad_physics_input_is_rejected;
mod bad_scenario_is_rejected;
mod bad_sweeps_are_refused_by_name;
mod bad_urdf_is_rejected;
mod bad_values_are_refused_by_name;
mod binary_alone_runs_the_builtins;
mod builtin_sweeps_run_from_anywhere;
mod cli_dynamics_and_ik;
mod cli_help_is_documented;
mod compare_tabulates_every_summary_number;
mod contact_law_matches_hand_formulas;
mod ctrl_c_ends_runs_cleanly;
mod dynamics_identities;
mod every_key_is_settable;
mod exit_codes_are_the_documented_ones;
mod failed_runs_keep_their_folder_and_stale_staging_goes;
mod figures_keep_text_off_the_data;
mod frictionless_arm_conserves_energy;
mod guarded_approach_reaches_the_wall;
mod health_tells_the_truth;
mod hybrid_control_law_recomputed;
mod ik_closed_forms_return_every_branch;
mod ik_fails_with_the_residual;
mod ik_round_trips_random_poses;
mod ik_wiping_path_is_reachable;
mod impedance_errors_name_their_key;
mod kinematics_matches_hand_computed_poses;
mod layers_point_one_way;
mod link_check_fires_on_the_obstacle;
mod matched_impedance_uses_its_twins_mean;
mod matched_run_folder_replays;
mod mesh_surfaces_match_analytic_shapes;
mod moment_law_keys;
mod mutated_scenarios_validate_or_are_refused_in_one_line;
mod new_surface_and_controller_plug_in;
mod no_input_panics_or_aborts;
mod pad_grid_spans_the_eraser_face;
mod pad_held_against_wall_converges;
mod paper_configuration_impedance_matters;
mod paper_scenarios_meet_figures;
mod parallel_runs_match_sequential_bit_for_bit;
mod pressed_start_moves_with_a_moving_surface;
mod pressed_start_moves_with_a_moving_wall;
mod primitive_surfaces_match_hand_formulas;
mod rapier_agrees_with_analytic_dynamics;
mod rapier_arm_follows_injected_torques;
mod readme_figure_is_current;
mod recorder_outputs_land_with_the_run;
mod replay_round_trips_the_trace;
mod reproduce_report_rows_follow_their_numbers;
mod rk4_step_is_fourth_order;
mod rpy6_urdf_is_the_papers_arm;
mod run_folder_reruns_anywhere;
mod run_writes_svg_plots_with_their_text;
mod runs_are_deterministic;
mod scenario_keys_doc_is_current;
mod scenarios_extend_and_resolve;
mod sensor_reads_the_pad_on_the_wall;
mod surface_queries_skip_far_and_start_warm;
mod surface_table_gives_the_walls_trace;
mod surface_written_outside_the_crate_is_pressed;
mod sweep_shards_and_resume_give_identical_results;
mod tilted_wall_lands_softly;
mod trace_columns_are_described_once;
mod trace_csv_has_applied_torques_and_measured_wrench;
mod trace_streams_with_a_bounded_copy;
mod tuned_envelope_samples;
mod unhealthy_runs_name_their_problems;
mod urdf_fixture_matches_hand_derivation;
mod wall_tilts_and_moves_along_its_normal;
mod work_is_bounded_up_front;
mod writes_stay_where_the_user_put_them;
