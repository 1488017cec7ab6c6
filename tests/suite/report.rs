//! Run reports: the per-episode CSV and the loss plot of a co-design run.

use task2morph::report::{
    EpisodeLog, Formats, PARAM_COLORS, PLOT_SIZE, ReportError, render_loss_plot, write_loss_plot,
};
use task2morph::task::{
    CodesignOptions, ControlInit, EpisodeRecord, Method, Scenario, Task, codesign,
};

fn tmp(name: &str) -> std::path::PathBuf {
    crate::common::scratch_file("report", name)
}

// a flip-box episode record with the given loss and terms.
fn record<'a>(
    index: usize,
    loss: f64,
    terms: &'a [(&'static str, f64)],
    morph: &'a [f64; 9],
) -> EpisodeRecord<'a> {
    EpisodeRecord {
        index,
        loss,
        terms,
        morph,
        controls: &[],
        dl_dp: morph,
    }
}

// the number of pixels within `tol` (per channel) of `rgb` in rows `rows` of an RGB8 buffer of
// PLOT_SIZE (thin lines are antialiased).
fn count_near(buf: &[u8], rows: std::ops::Range<u32>, rgb: [u8; 3], tol: u8) -> usize {
    let row_bytes = 3 * PLOT_SIZE.0 as usize;
    buf[rows.start as usize * row_bytes..rows.end as usize * row_bytes]
        .chunks_exact(3)
        .filter(|p| p.iter().zip(rgb).all(|(a, b)| a.abs_diff(b) <= tol))
        .count()
}

#[test]
fn log_tracks_best_loss_and_csv_round_trips() {
    let mut log = EpisodeLog::new(Scenario::FlipBox);
    let morph = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.0 / 3.0];
    let losses = [10.0, 12.5, 7.25, 9.0, 0.1 + 0.2];
    for (i, &l) in losses.iter().enumerate() {
        let terms = [("f_u", l / 10.0), ("f_touch", l / 3.0), ("f_flip", 0.0)];
        log.push(&record(i, l, &terms, &morph)).unwrap();
    }
    let best: Vec<f64> = log.rows.iter().map(|r| r.best_loss).collect();
    assert_eq!(best, [10.0, 10.0, 7.25, 7.25, 0.1 + 0.2]);
    let csv = log.to_csv();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 3 + 3 + 9);
    assert_eq!(
        &header[..6],
        ["episode", "loss", "best_loss", "f_u", "f_touch", "f_flip"]
    );
    assert_eq!(header[6], "joint_1_width");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), losses.len());
    for (r, row) in log.rows.iter().zip(&rows) {
        assert_eq!(row[0], r.episode as f64);
        assert_eq!(
            row[1].to_bits(),
            r.loss.to_bits(),
            "loss must round-trip exactly"
        );
        assert_eq!(row[2], r.best_loss);
        assert_eq!(&row[3..6], r.terms.as_slice());
        assert_eq!(&row[6..], r.morph.as_slice());
    }
}

#[test]
fn log_rejects_terms_of_another_scenario_and_empty_logs() {
    let mut log = EpisodeLog::new(Scenario::FlipBox);
    let morph = [1.0; 9];
    let err = log
        .push(&record(3, 1.0, &[("f_u", 1.0), ("f_task", 2.0)], &morph))
        .unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("episode 3") && msg.contains("f_task"), "{msg}");
    assert!(log.rows.is_empty());
    let empty = log.write_csv(&tmp("empty.csv")).unwrap_err();
    assert!(matches!(empty, ReportError::Empty), "{empty}");
    assert!(!tmp("empty.csv").exists());
    assert!(matches!(
        render_loss_plot("t", &log),
        Err(ReportError::Empty)
    ));
}

#[test]
fn plot_draws_loss_terms_and_morphology_and_rejects_non_finite_values() {
    let mut log = EpisodeLog::new(Scenario::FlipBox);
    for i in 0..40 {
        let l = 1000.0 * (-(i as f64) / 10.0).exp() + 5.0;
        let terms = [("f_u", 0.1), ("f_touch", l / 2.0), ("f_flip", l / 1000.0)];
        // Nine separate parameter curves, drifting apart.
        let morph: [f64; 9] = std::array::from_fn(|k| 1.0 + 0.2 * k as f64 * (i as f64 / 40.0));
        log.push(&record(i, l, &terms, &morph)).unwrap();
    }
    let buf = render_loss_plot("flip-box test", &log).unwrap();
    assert_eq!(buf.len(), (PLOT_SIZE.0 * PLOT_SIZE.1 * 3) as usize);
    let (upper, lower) = (0..PLOT_SIZE.1 / 2, PLOT_SIZE.1 * 13 / 20..PLOT_SIZE.1);
    // Above: the best-so-far curve (dark blue, 3 px) and the two larger terms (green, red).
    let near = |rows: &std::ops::Range<u32>, rgb, tol| count_near(&buf, rows.clone(), rgb, tol);
    assert!(
        near(&upper, [20, 50, 160], 0) > 1000,
        "best-so-far curve missing"
    );
    assert!(
        near(&upper, [30, 150, 60], 40) > 300,
        "f_touch curve missing"
    );
    assert!(
        near(&upper, [190, 40, 60], 40) > 300,
        "f_flip curve missing"
    );
    assert_eq!(
        near(&lower, [20, 50, 160], 0),
        0,
        "loss curve in the P panel"
    );
    // Below: each of the nine parameter curves (more than its legend swatch).
    for (k, &(r, g, b)) in PARAM_COLORS.iter().enumerate() {
        assert!(near(&lower, [r, g, b], 0) > 300, "P{k} curve missing");
    }
    let morph = [1.0; 9];
    // A NaN loss is an error, not a silent gap.
    let terms = [("f_u", 0.1), ("f_touch", 1.0), ("f_flip", 1.0)];
    log.push(&record(40, f64::NAN, &terms, &morph)).unwrap();
    let err = render_loss_plot("t", &log).unwrap_err();
    assert!(err.to_string().contains("NaN"), "{err}");
    log.rows.pop();
    let mut bad_p = morph;
    bad_p[4] = f64::INFINITY;
    log.push(&record(40, 1.0, &terms, &bad_p)).unwrap();
    let err = render_loss_plot("t", &log).unwrap_err();
    assert!(err.to_string().contains("inf"), "{err}");
}

#[test]
fn codesign_run_logs_every_episode_and_writes_a_png() {
    let task = Task::new(Scenario::FingerReach, &Scenario::FingerReach.default_task()).unwrap();
    let mut options = CodesignOptions::new(Method::DiffHand);
    options.lbfgsb.max_iter = 4;
    options.controls = ControlInit::Uniform(2);
    let mut log = EpisodeLog::new(task.scenario);
    let result = codesign(&task, &options, &mut log).unwrap();
    assert_eq!(log.rows.len(), result.episodes);
    let losses: Vec<f64> = log.rows.iter().map(|r| r.loss).collect();
    assert_eq!(losses, result.episode_losses);
    assert_eq!(log.rows.last().unwrap().best_loss, result.best_loss);
    let path = tmp("reach.loss.png");
    let files = write_loss_plot(&path, Formats::default(), "finger-reach diffhand", &log).unwrap();
    assert_eq!(files, [path.clone(), tmp("reach.loss.svg")]);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), PLOT_SIZE);
    assert_eq!(info.color_type, png::ColorType::Rgb);
}
