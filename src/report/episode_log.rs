//! The per-episode table of a co-design run: loss, best loss so far, the unweighted loss terms
//! and the morphology P of every episode, as an observer that fills it and a CSV writer.

use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::Path;

use super::ReportError;
use crate::morph::{NUM_PARAMS, PARAM_KEYS};
use crate::task::{EpisodeObserver, EpisodeRecord, Scenario, Task};

/// One episode of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRow {
    /// Episode index (0-based).
    pub episode: usize,
    /// Loss of the episode.
    pub loss: f64,
    /// Lowest loss of this and all earlier episodes.
    pub best_loss: f64,
    /// Unweighted loss terms, in [`Scenario::loss_terms`] order.
    pub terms: Vec<f64>,
    /// The morphology P of the episode.
    pub morph: [f64; NUM_PARAMS],
}

/// Every episode of a co-design run; an [`EpisodeObserver`] that logs the episodes it sees.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeLog {
    /// The scenario whose loss terms the rows hold.
    pub scenario: Scenario,
    /// The episodes, in order.
    pub rows: Vec<EpisodeRow>,
    /// The first observed episode whose term names did not match the scenario's (index, names),
    /// reported by [`Self::check`].
    mismatch: Option<(usize, Vec<&'static str>)>,
}

impl EpisodeLog {
    /// An empty log for `scenario`.
    pub fn new(scenario: Scenario) -> Self {
        EpisodeLog {
            scenario,
            rows: Vec::new(),
            mismatch: None,
        }
    }

    /// Appends an episode. Its terms must be the scenario's loss terms, in order.
    pub fn push(&mut self, ep: &EpisodeRecord<'_>) -> Result<(), ReportError> {
        let names = || self.scenario.loss_terms().iter().map(|t| t.name);
        if !names().eq(ep.terms.iter().map(|t| t.0)) {
            return Err(ReportError::Terms {
                episode: ep.index,
                expected: names().collect(),
                got: ep.terms.iter().map(|t| t.0).collect(),
            });
        }
        let best_loss = self
            .rows
            .last()
            .map_or(ep.loss, |r| r.best_loss.min(ep.loss));
        self.rows.push(EpisodeRow {
            episode: ep.index,
            loss: ep.loss,
            best_loss,
            terms: ep.terms.iter().map(|t| t.1).collect(),
            morph: *ep.morph,
        });
        Ok(())
    }

    /// Ok when the log holds an episode and every observed episode was logged; else
    /// [`ReportError::Empty`] or the first mismatch.
    pub fn check(&self) -> Result<(), ReportError> {
        match &self.mismatch {
            Some((episode, got)) => Err(ReportError::Terms {
                episode: *episode,
                expected: self.scenario.loss_terms().iter().map(|t| t.name).collect(),
                got: got.clone(),
            }),
            None if self.rows.is_empty() => Err(ReportError::Empty),
            None => Ok(()),
        }
    }

    /// The table as CSV text: a header `episode,loss,best_loss,<terms…>,<P keys…>` (the
    /// parameters' [`PARAM_KEYS`]), then one line per episode; numbers round-trip exactly.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("episode,loss,best_loss");
        for t in self.scenario.loss_terms() {
            s.push(',');
            s.push_str(t.name);
        }
        for key in PARAM_KEYS {
            s.push(',');
            s.push_str(key);
        }
        s.push('\n');
        for r in &self.rows {
            let _ = write!(s, "{},{:?},{:?}", r.episode, r.loss, r.best_loss);
            for v in r.terms.iter().chain(r.morph.iter()) {
                let _ = write!(s, ",{v:?}");
            }
            s.push('\n');
        }
        s
    }

    /// Writes [`Self::to_csv`] to `path` atomically.
    pub fn write_csv(&self, path: &Path) -> Result<(), ReportError> {
        self.check()?;
        crate::fs::write_atomic(path, self.to_csv().as_bytes()).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

impl EpisodeObserver for EpisodeLog {
    fn on_episode(&mut self, _task: &Task, episode: &EpisodeRecord<'_>) -> ControlFlow<()> {
        if let Err(ReportError::Terms { episode, got, .. }) = self.push(episode) {
            self.mismatch.get_or_insert((episode, got));
        }
        ControlFlow::Continue(())
    }
}
