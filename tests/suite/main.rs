//! The integration tests, one module per area, in one test binary: the library (with egui and
//! Rerun) is linked once instead of once per file (docs/testing.md). Modules that need an optional
//! feature are compiled with it only.

mod common;

mod bad_input;
mod bench_cli;
mod bundled_models;
mod ceiling;
mod cli_errors;
mod convex_contact;
mod cross_schedule;
mod ctrl_c_runs;
mod design_check;
mod experiment;
mod figures;
mod fuzz_corpus;
mod net;
mod no_overwrite;
mod object_files;
mod readme_design;
#[cfg(feature = "rerun")]
mod record_rrd;
mod refit_warm;
mod reliability;
mod report;
#[cfg(feature = "studio")]
mod rollout_video;
mod run_files;
mod scene_values;
mod sim_errors;
mod sim_gradients;
#[cfg(feature = "studio")]
mod soak_driver;
#[cfg(feature = "studio")]
mod soak_report;
#[cfg(feature = "studio")]
mod studio_demo;
#[cfg(feature = "studio")]
mod studio_habits;
#[cfg(feature = "studio")]
mod studio_look;
#[cfg(feature = "studio")]
mod studio_objects;
#[cfg(feature = "studio")]
mod studio_record;
#[cfg(feature = "studio")]
mod studio_record_size;
#[cfg(feature = "studio")]
mod studio_soak;
#[cfg(feature = "studio")]
mod studio_start;
#[cfg(feature = "studio")]
mod studio_ui;
mod task2morph_cli;
mod task_cli;
mod task_codesign;
mod task_codesign_failures;
mod task_gradients;
mod task_observer;
mod task_scenes;
mod task_start_protection;
mod train;
mod train_objective;
mod turn_wheel;
mod urdf_si;
