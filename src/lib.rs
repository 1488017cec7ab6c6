//! task2morph: task-inspired robot morphology.
//!
//! A differentiable articulated rigid-body simulator with penalty contact ([`sim`]),
//! cage-based finger morphology, bounded L-BFGS-B co-design and the Task2Morph
//! task-to-morphology mapping, and the design [`studio`] (egui).
#![warn(missing_docs)]

pub mod cli;
pub mod experiment;
pub mod fs;
pub mod morph;
pub mod net;
pub mod optim;
pub mod record;
pub mod report;
pub mod sim;
pub mod studio;
pub mod task;
pub mod train;
