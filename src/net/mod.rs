//! The Task2Morph task-to-morphology network (docs/scenarios.md §9): an MLP `n_in -> 32 -> 32 -> 9`
//! from task features (normalised by the scenario's feature ranges) to a morphology P (a sigmoid
//! maps every output into the morphology bounds), with a hand-written backward pass, model files
//! that carry their scenario, ranges, bounds and provenance, and the trained models bundled with
//! the program ([`bundled_model`]).
//!
//! ```
//! use task2morph::net::MorphNet;
//! use task2morph::morph::DesignBounds;
//! use task2morph::task::Scenario;
//! let net = MorphNet::new(Scenario::FlipBox, DesignBounds::uniform(0.5, 3.0), &[32, 32], 7).unwrap();
//! let p = net.predict(&[15.0, 0.0, 5.0, 5.0, 5.0]).unwrap();
//! assert!(p.iter().all(|v| (0.5..=3.0).contains(v)));
//! ```

mod bundled;
mod error;
mod fit;
mod mlp;
mod model_file;
mod morph_net;

pub use bundled::{bundled_model, model_for};
pub use error::NetError;
pub use fit::{FitOptions, FitPair, MemberFit, fit_ensemble};
pub use mlp::{Activations, Layer, Mlp};
pub use model_file::{MODEL_FORMAT, MODEL_FORMAT_VERSION, ModelFile};
pub use morph_net::{DEFAULT_HIDDEN, MorphNet, Prediction, Provenance};
