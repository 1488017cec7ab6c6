//! Observers stop co-design runs: an observer that returns `Break` (or a raised [`CancelFlag`])
//! ends the run after the current episode with stop reason `Cancelled`, at an accepted iterate.

use std::ops::ControlFlow;

use task2morph::report::EpisodeLog;
use task2morph::task::{
    CANCELLED, CancelFlag, CodesignOptions, EpisodeObserver, EpisodeRecord, FanOut, Method,
    Scenario, Task, codesign,
};

// breaks on the episode with index `stop_at`, counting what it sees.
struct StopAt {
    stop_at: usize,
    seen: usize,
}

impl EpisodeObserver for StopAt {
    fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        self.seen += 1;
        if ep.index == self.stop_at {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

fn reach() -> Task {
    let s = Scenario::FingerReach;
    Task::new(s, &s.default_task()).unwrap()
}

#[test]
fn an_observer_that_breaks_cancels_the_run_after_that_episode() {
    let task = reach();
    let mut options = CodesignOptions::new(Method::DiffHand);
    options.lbfgsb.max_iter = 50;
    let mut stop = StopAt {
        stop_at: 4,
        seen: 0,
    };
    let mut log = EpisodeLog::new(task.scenario);
    let mut fan = FanOut::new().with(&mut stop).with(&mut log);
    let r = codesign(&task, &options, &mut fan).unwrap();
    drop(fan);
    assert_eq!(r.stop_reason, CANCELLED);
    assert!(
        r.stop_message.starts_with("cancelled"),
        "{}",
        r.stop_message
    );
    assert_eq!(r.episodes, 5);
    assert_eq!(stop.seen, 5);
    assert_eq!(log.rows.len(), 5, "the fan-out hands every episode on");
    assert!(r.iterations < 50);
    assert!(r.loss.is_finite() && r.loss <= r.initial_loss);
}

#[test]
fn a_cancel_flag_raised_from_another_thread_stops_the_run() {
    let task = reach();
    let mut options = CodesignOptions::new(Method::DiffHand);
    options.lbfgsb.max_iter = 1000;
    let flag = CancelFlag::new();
    let remote = flag.clone();
    // tells the other thread (once) that episode 2 is done.
    struct Notify(Option<std::sync::mpsc::Sender<()>>, usize);
    impl EpisodeObserver for Notify {
        fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
            self.1 += 1;
            if ep.index == 2
                && let Some(tx) = self.0.take()
            {
                let _ = tx.send(());
            }
            ControlFlow::Continue(())
        }
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let canceller = std::thread::spawn(move || {
        rx.recv().unwrap();
        remote.cancel();
    });
    let mut notify = Notify(Some(tx), 0);
    let mut flag_observer = flag.clone();
    let mut fan = FanOut::new().with(&mut notify).with(&mut flag_observer);
    let r = codesign(&task, &options, &mut fan).unwrap();
    drop(fan);
    canceller.join().unwrap();
    assert!(flag.is_cancelled());
    assert_eq!(r.stop_reason, CANCELLED);
    assert_eq!(r.episodes, notify.1);
    assert!(r.episodes >= 3 && r.iterations < 1000);
}
