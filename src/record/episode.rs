//! The per-episode data a [`crate::record::Recorder`] logs on the `episode` timeline.

use crate::morph::FingerGeometry;

/// One co-design episode: its loss, named loss terms, morphology and deformed finger.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeEntry<'a> {
    /// Total loss.
    pub loss: f64,
    /// Named loss terms (each becomes a series under [`super::paths::LOSS_TERMS`]).
    pub terms: &'a [(String, f64)],
    /// Morphology parameters P (usually 9).
    pub morph: &'a [f64],
    /// The deformed finger for P; `None` logs no meshes for this episode.
    pub geometry: Option<&'a FingerGeometry>,
}
