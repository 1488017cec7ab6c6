//! task2morph: task-inspired robot morphology.
//!
//! A differentiable articulated rigid-body simulator with penalty contact ([`sim`]),
//! cage-based finger morphology, bounded L-BFGS-B co-design and the Task2Morph
//! task-to-morphology mapping, and the design studio (egui, module `studio`).
//!
//! Cargo features (both on by default): `studio` (the egui studio, module `studio`, and the
//! `studio` subcommand) and `rerun` (Rerun recordings, module `record`, and `design
//! --save/--spawn/--connect`). Without them (`--no-default-features`) the crate is the headless
//! core: simulator, morphology, co-design, reports and the rest of the command line.

// The command line: the `task2morph` binary's and the Python module's (`python/`), not a library
// API, so it is left out of the documentation (ARCHITECTURE.md, "The public API for a library
// user"). Both are other crates, so it stays `pub`.
#[doc(hidden)]
pub mod cli;
pub mod experiment;
pub mod fs;
pub mod morph;
pub mod net;
pub mod one_line;
pub mod optim;
#[cfg(feature = "rerun")]
pub mod record;
pub mod report;
pub mod sim;
#[cfg(feature = "studio")]
pub mod studio;
pub mod task;
pub mod train;
