//! The viewer layout (blueprint): the 3D scene, the loss curves and the morphology parameters
//! side by side.

use std::path::Path;

use rerun::blueprint::{
    Blueprint, BlueprintActivation, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextLogView,
    TimeSeriesView, Vertical,
};
use rerun::external::re_log_encoding::Encoder;
use rerun::log::LogMsg;

use super::{APP_ID, RecordError, paths};

/// The task2morph layout: a column with the simulated scene above the finger design, a column
/// with the total loss and the loss terms, and a column with the morphology parameters.
pub(crate) fn default_blueprint() -> Blueprint {
    Blueprint::new(run_layout())
}

// the views of one run: the scene and the finger, the loss curves, the morphology.
fn run_layout() -> Horizontal {
    Horizontal::new([
        Vertical::new([
            Spatial3DView::new("Scene (best rollout)")
                .with_origin(paths::SCENE)
                .into(),
            Spatial3DView::new("Finger design")
                .with_origin(paths::FINGER)
                .into(),
        ])
        .with_name("3D")
        .with_row_shares([3.0, 2.0])
        .into(),
        Vertical::new([
            TimeSeriesView::new("Loss").with_origin(paths::LOSS).into(),
            TimeSeriesView::new("Loss terms")
                .with_origin(paths::LOSS_TERMS)
                .into(),
        ])
        .with_name("Loss")
        .into(),
        TimeSeriesView::new("Morphology P")
            .with_origin(paths::MORPH_PARAMS)
            .into(),
    ])
    .with_column_shares([2.0, 1.0, 1.0])
}

/// The layout of a recorded studio session (`studio --record`): a tab with the run views of
/// [`default_blueprint`] (the fine-tune), a tab with the task, the prediction and its spread, the
/// Mapping view and the session's events, and a tab with the compare arms.
pub(crate) fn session_blueprint() -> Blueprint {
    let arm = |method: &str| {
        let root = paths::compare_arm(method);
        Vertical::new([
            Spatial3DView::new(format!("{method}: best rollout"))
                .with_origin(format!("{root}/{}", paths::SCENE))
                .into(),
            TimeSeriesView::new(format!("{method}: loss"))
                .with_origin(format!("{root}/{}", paths::LOSS))
                .into(),
        ])
        .with_name(method.to_string())
        .into()
    };
    let session = Horizontal::new([
        Vertical::new([
            TimeSeriesView::new("Task").with_origin(paths::TASK).into(),
            TimeSeriesView::new("Predicted P")
                .with_origin(paths::PREDICTION_P)
                .into(),
            TimeSeriesView::new("Spread of the prediction")
                .with_origin(paths::PREDICTION_SPREAD)
                .into(),
        ])
        .into(),
        Vertical::new([
            Spatial2DView::new("Mapping: P along the feature (0..1 of its range)")
                .with_origin("mapping")
                .into(),
            TextLogView::new("Session")
                .with_origin(paths::STUDIO_EVENTS)
                .into(),
        ])
        .into(),
    ])
    .with_name("Session");
    Blueprint::new(Tabs::new([
        session.into(),
        run_layout().with_name("Fine-tune").into(),
        Horizontal::new([arm("task2morph"), arm("diffhand")])
            .with_name("Compare")
            .into(),
    ]))
}

/// Activation used when a recording carries the layout: active now and the app default.
pub(crate) fn activation() -> BlueprintActivation {
    BlueprintActivation {
        make_active: true,
        make_default: true,
    }
}

/// Encodes the messages of `blueprint` (application [`APP_ID`]) as a blueprint file (`.rbl`).
pub(crate) fn blueprint_bytes(blueprint: &Blueprint) -> Result<Vec<u8>, RecordError> {
    let enc_err = |e: &dyn std::fmt::Display| RecordError::Encode {
        path: "<blueprint>".into(),
        message: e.to_string(),
    };
    // Route the blueprint through an in-memory stream, then keep only the blueprint store.
    let (rec, storage) = rerun::RecordingStreamBuilder::new(APP_ID)
        .blueprint()
        .memory()?;
    blueprint.send(&rec, activation())?;
    rec.flush_blocking()
        .map_err(|e| RecordError::Flush(e.to_string()))?;
    let msgs = storage.take();
    let blueprint_id = msgs
        .iter()
        .find_map(|m| match m {
            LogMsg::BlueprintActivationCommand(cmd) => Some(cmd.blueprint_id.clone()),
            _ => None,
        })
        .ok_or_else(|| enc_err(&"the blueprint produced no activation command"))?;
    let mut encoder = Encoder::<Vec<u8>>::local().map_err(|e| enc_err(&e))?;
    // Like the Python SDK's `Blueprint.save`: the blueprint store, then its activation command.
    for m in msgs.iter().filter(|m| m.store_id() == &blueprint_id) {
        encoder.append(m).map_err(|e| enc_err(&e))?;
    }
    encoder.finish().map_err(|e| enc_err(&e))?;
    encoder.into_inner().map_err(|e| enc_err(&e))
}

/// Writes the default viewer layout (the design run's blueprint) to `path` (conventionally `layouts/task2morph.rbl`).
pub fn write_layout(path: &Path) -> Result<(), RecordError> {
    let bytes = blueprint_bytes(&default_blueprint()).map_err(|e| match e {
        RecordError::Encode { message, .. } => RecordError::Encode {
            path: path.display().to_string(),
            message,
        },
        other => other,
    })?;
    std::fs::write(path, bytes).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}
