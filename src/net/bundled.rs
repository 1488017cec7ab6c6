//! The trained models shipped with the program (`assets/models/`, made by `task2morph train`;
//! the command and seed of each are in the file and in `assets/models/README.md`).

use super::error::NetError;
use super::morph_net::MorphNet;
use crate::task::Scenario;

// the embedded model file (name, text) of a scenario, if one is bundled (its definition says).
fn bundled_text(scenario: Scenario) -> Option<(&'static str, &'static str)> {
    scenario.bundled_model().map(|m| (m.file, m.text))
}

/// The bundled trained model of `scenario`: `None` when none is shipped, an error if the embedded
/// file does not load (which a test rules out).
pub fn bundled_model(scenario: Scenario) -> Option<Result<MorphNet, NetError>> {
    bundled_text(scenario).map(|(name, text)| {
        MorphNet::from_json(
            text,
            &format!("<embedded>/assets/models/{name}"),
            Some(scenario),
        )
    })
}

/// The network for `scenario`: the model file at `path` when given, else the bundled model.
/// Returns it with the name a result file records (the path, or `bundled:NAME`).
pub fn model_for(
    scenario: Scenario,
    path: Option<&std::path::Path>,
) -> Result<(MorphNet, String), NetError> {
    match path {
        Some(p) => Ok((MorphNet::load(p, Some(scenario))?, p.display().to_string())),
        None => match bundled_model(scenario) {
            Some(net) => Ok((
                net?,
                format!("bundled:{}", bundled_text(scenario).map_or("", |t| t.0)),
            )),
            None => Err(NetError::Invalid(format!(
                "no trained model is bundled for {scenario}; pass --model FILE (made by `task2morph train`)"
            ))),
        },
    }
}
