//! The scale recipe of Task2Morph training (docs/mapping.md): a round of tasks is co-designed at
//! once from the same ensemble on both cores (each task with several starts, the lowest final
//! loss giving the target), the admitted results join every earlier one, and the ensemble is
//! refitted offline with a held-out split and early stopping. Results are collected in task
//! order, so the same seed gives the same model bit for bit whatever the thread count, and a run
//! resumes at any round boundary.

use rayon::prelude::*;

use super::buffer::Experience;
use super::error::TrainError;
use super::online::{TrainRow, Trainer, morph_mse, run_options, task_term};
use super::options::ScaleOptions;
use super::sampling::{TaskStream, derive_seed, member_seeds, nth_control_start, sample_task};
use crate::morph::NUM_PARAMS;
use crate::net::{FitOptions, FitPair, MemberFit, fit_ensemble};
use crate::task::{CodesignResult, ControlInit, Method, NoObserver, Task, codesign};

// the stream word of the control starts after the first.
const EXTRA_CONTROLS: u64 = 3;

// the control start of start `k` of training task `i` (start 0: the task's own).
fn start_controls(seed: u64, i: usize, k: usize) -> ControlInit {
    nth_control_start(seed, TaskStream::Train, EXTRA_CONTROLS, i, k)
}

impl Trainer {
    // the best of the starts of training task `i` from the prediction `predicted`.
    fn scale_task(
        &self,
        sc: &ScaleOptions,
        i: usize,
        predicted: [f64; NUM_PARAMS],
    ) -> Result<(Task, CodesignResult, usize), TrainError> {
        let scenario = self.options.scenario()?;
        let seed = self.options.seed;
        let features = sample_task(scenario, seed, TaskStream::Train, i);
        let task = Task::new(scenario, &features)?;
        let mut best: Option<CodesignResult> = None;
        let mut episodes = 0;
        for k in 0..sc.starts {
            let p0 = if k % 2 == 0 {
                predicted
            } else {
                [1.0; NUM_PARAMS]
            };
            let copts = run_options(
                Method::DiffHand,
                p0,
                &self.options,
                start_controls(seed, i, k),
            );
            let r = codesign(&task, &copts, &mut NoObserver)?;
            episodes += r.episodes;
            if best.as_ref().is_none_or(|b| r.loss < b.loss) {
                best = Some(r);
            }
        }
        Ok((task, best.expect("at least one start"), episodes))
    }

    /// The next round of the scale recipe: its tasks co-designed in parallel from the current
    /// ensemble, their log rows and admitted results appended in task order, then the refit
    /// (warm after every round but the last, from fresh weights with the full fit settings
    /// after the last). Returns the round's last row.
    pub(crate) fn scale_round(&mut self) -> Result<&TrainRow, TrainError> {
        let sc = self
            .options
            .scale
            .ok_or_else(|| TrainError::Invalid("not a scale-recipe run".into()))?;
        let scenario = self.options.scenario()?;
        let (first, end) = (
            self.next_task,
            (self.next_task + sc.round).min(self.options.tasks),
        );
        let predicted = (first..end)
            .map(|i| {
                self.net.predict(&sample_task(
                    scenario,
                    self.options.seed,
                    TaskStream::Train,
                    i,
                ))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let this = &*self;
        let outcomes = (first..end)
            .into_par_iter()
            .zip(predicted.par_iter())
            .map(|(i, p)| this.scale_task(&sc, i, *p).map(|r| (i, *p, r)))
            .collect::<Result<Vec<_>, TrainError>>()?;
        for (i, p0, (task, result, episodes)) in outcomes {
            let term = task_term(scenario, &result);
            let admitted = self
                .options
                .admits(term, result.loss, result.initial_loss)?;
            if admitted {
                self.buffer.push(Experience {
                    features: task.features.clone(),
                    morph: result.morph,
                });
            }
            self.log.push(TrainRow {
                task: i,
                features: task.features.clone(),
                p0,
                morph: result.morph,
                first_loss: result.initial_loss,
                final_loss: result.loss,
                task_term: term,
                admitted,
                net_mse: morph_mse(&p0, &result.morph),
                buffer_len: self.buffer.len(),
                episodes,
            });
        }
        self.next_task = end;
        let last = self.is_done();
        self.refit(&sc, last)?;
        Ok(self.log.last().expect("a round has at least one task"))
    }

    // the ensemble refitted on every admitted result (warm: from the current members, at most
    // `round_epochs` epochs; final: from fresh weights with the full fit settings).
    fn refit(&mut self, sc: &ScaleOptions, last: bool) -> Result<Vec<MemberFit>, TrainError> {
        let mut fit = sc.fit;
        if !last {
            fit.max_epochs = sc.round_epochs;
        }
        let seed = derive_seed(
            self.options.seed,
            TaskStream::Train,
            0xF1,
            if last {
                u64::MAX
            } else {
                self.next_task as u64
            },
        );
        self.fit_buffer(&fit, &member_seeds(seed, sc.members), !last)
    }

    /// The ensemble refitted on every experience in the buffer (one member per seed, `warm`:
    /// from the current members), its reports appended to [`Trainer::fits`]; the scale and
    /// objective recipes' refit after a round.
    pub(crate) fn fit_buffer(
        &mut self,
        fit: &FitOptions,
        seeds: &[u64],
        warm: bool,
    ) -> Result<Vec<MemberFit>, TrainError> {
        let rows: Vec<&Experience> = self.buffer.rows().collect();
        let pairs: Vec<FitPair<'_>> = rows
            .iter()
            .map(|e| FitPair {
                features: &e.features,
                morph: &e.morph,
            })
            .collect();
        let (net, report) = fit_ensemble(&self.net, &pairs, seeds, warm, fit)?;
        self.net = net;
        self.fits.push(report.clone());
        Ok(report)
    }
}
