//! The per-episode table of a co-design run: loss, best loss so far, the unweighted loss terms
//! and the morphology P of every episode, as an observer that fills it and a CSV writer. A run
//! of two starts logs both starts' episodes, each row naming its start and whether it was kept.

use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::Path;

use super::ReportError;
use crate::morph::{NUM_PARAMS, PARAM_KEYS};
use crate::task::{EpisodeObserver, EpisodeRecord, Scenario, StartEpisodes, Task};

/// One episode of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRow {
    /// Episode index (0-based).
    pub episode: usize,
    /// Loss of the episode.
    pub loss: f64,
    /// Lowest loss of this and all earlier episodes (of its start, in a run of several).
    pub best_loss: f64,
    /// Unweighted loss terms, in [`Scenario::loss_terms`] order.
    pub terms: Vec<f64>,
    /// The morphology P of the episode.
    pub morph: [f64; NUM_PARAMS],
    /// The start that ran it, in a run of several (`joint`, `controls-only`).
    pub start: Option<&'static str>,
}

/// Every episode of a co-design run; an [`EpisodeObserver`] that logs the episodes it sees.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeLog {
    /// The scenario whose loss terms the rows hold.
    pub scenario: Scenario,
    /// The episodes, in order.
    pub rows: Vec<EpisodeRow>,
    /// The start the run kept, in a run of several.
    pub kept: Option<&'static str>,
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
            kept: None,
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
            start: None,
        });
        Ok(())
    }

    /// Replaces the rows with every episode of a run of several starts (in the order they ran
    /// side by side), each naming its start; the best loss so far is each start's own.
    pub fn set_starts(&mut self, starts: &StartEpisodes) {
        let mut best: Vec<(&str, f64)> = Vec::new();
        self.rows = starts
            .episodes
            .iter()
            .enumerate()
            .map(|(episode, e)| {
                let best_loss = match best.iter_mut().find(|b| b.0 == e.start) {
                    Some(b) => {
                        b.1 = b.1.min(e.loss);
                        b.1
                    }
                    None => {
                        best.push((e.start, e.loss));
                        e.loss
                    }
                };
                EpisodeRow {
                    episode,
                    loss: e.loss,
                    best_loss,
                    terms: e.terms.iter().map(|t| t.1).collect(),
                    morph: e.morph,
                    start: Some(e.start),
                }
            })
            .collect();
        self.kept = Some(starts.kept);
        let names = || self.scenario.loss_terms().iter().map(|t| t.name);
        self.mismatch = starts
            .episodes
            .iter()
            .enumerate()
            .find(|(_, e)| !names().eq(e.terms.iter().map(|t| t.0)))
            .map(|(i, e)| (i, e.terms.iter().map(|t| t.0).collect()));
    }

    /// Whether `row` belongs to the kept start (every row of a run of one start does).
    pub fn is_kept(&self, row: &EpisodeRow) -> bool {
        row.start.is_none() || row.start == self.kept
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
    /// A run of several starts has two more columns after `episode`: `start` (its name) and
    /// `kept` (1 for the kept start's episodes, else 0).
    pub fn to_csv(&self) -> String {
        let several = self.kept.is_some();
        let mut s = String::from("episode");
        if several {
            s.push_str(",start,kept");
        }
        s.push_str(",loss,best_loss");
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
            let _ = write!(s, "{}", r.episode);
            if several {
                let kept = u8::from(self.is_kept(r));
                let _ = write!(s, ",{},{kept}", r.start.unwrap_or_default());
            }
            let _ = write!(s, ",{:?},{:?}", r.loss, r.best_loss);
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
    fn on_starts(&mut self, starts: &StartEpisodes) {
        self.set_starts(starts);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::StartEpisode;

    #[test]
    fn a_log_of_two_starts_holds_both_with_their_start_and_kept_columns() {
        let s = Scenario::FlipBox;
        let terms: Vec<(&'static str, f64)> =
            s.loss_terms().iter().map(|t| (t.name, 1.0)).collect();
        let ep = |start, loss| StartEpisode {
            start,
            loss,
            terms: terms.clone(),
            morph: [1.0; NUM_PARAMS],
        };
        let mut log = EpisodeLog::new(s);
        log.set_starts(&StartEpisodes {
            episodes: vec![ep("joint", 5.0), ep("controls-only", 4.0), ep("joint", 3.0)],
            kept: "joint",
        });
        log.check().unwrap();
        let csv = log.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert!(
            lines[0].starts_with("episode,start,kept,loss,best_loss,"),
            "{}",
            lines[0]
        );
        assert_eq!(lines.len(), 4);
        assert!(lines[1].starts_with("0,joint,1,5.0,5.0,"), "{}", lines[1]);
        assert!(
            lines[2].starts_with("1,controls-only,0,4.0,4.0,"),
            "{}",
            lines[2]
        );
        // the best so far is each start's own.
        assert!(lines[3].starts_with("2,joint,1,3.0,3.0,"), "{}", lines[3]);
        assert!(log.is_kept(&log.rows[0]) && !log.is_kept(&log.rows[1]));
    }
}
