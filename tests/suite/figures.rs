//! Every figure written by `design`, `train` and `experiment`, drawn as SVG with extreme inputs
//! (one task, equal values, a range of one decade and one of six): each axis has at least two
//! distinct tick labels (docs/figures.md).

use std::collections::BTreeMap;

use crate::common::{bin, words};

use task2morph::experiment::{
    ExperimentKind, ExperimentSpec, MethodRun, TaskOutcome, results_header, sweep_feature,
    write_mapping, write_outputs,
};
use task2morph::experiment::{LOSS_LEGEND, TruthPoint, TruthSweep, truth_search};
use task2morph::morph::DesignBounds;
use task2morph::net::MorphNet;
use task2morph::report::{EpisodeLog, Formats, render_loss_plot_svg};
use task2morph::task::{EpisodeRecord, Scenario};
use task2morph::train::{TrainRow, write_training_log};

const SVG: Formats = Formats {
    png: false,
    svg: true,
};

// The extreme inputs: a name and the values (losses) of each task or episode.
fn cases() -> Vec<(&'static str, Vec<f64>)> {
    let decades = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
            .collect()
    };
    vec![
        ("one task", vec![3.5]),
        ("equal values", vec![7.0; 4]),
        ("one decade", decades(2604.0, 5434.0, 3)),
        ("six decades", decades(1e-3, 1e3, 7)),
    ]
}

// The numeric texts of an SVG, as (x, y, text).
fn numeric_texts(svg: &str) -> Vec<(f64, f64, String)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let attr = |name: &str| -> Option<f64> {
                let rest = t.split(&format!(" {name}=\"")).nth(1)?;
                rest.split('"').next()?.parse().ok()
            };
            let body = t.split_once('>')?.1.split("</text").next()?.trim();
            body.parse::<f64>().ok()?;
            Some((attr("x")?, attr("y")?, body.to_string()))
        })
        .collect()
}

// The tick labels of each panel of an SVG, top to bottom: (x axis, y axis). An x axis is a row
// of at least two numeric labels at one height; its panel's y axis is the largest column of
// numeric labels at one x between that row and the row above.
fn axes(svg: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let texts = numeric_texts(svg);
    let mut rows: BTreeMap<i64, Vec<String>> = BTreeMap::new();
    for (_, y, text) in &texts {
        rows.entry(*y as i64).or_default().push(text.clone());
    }
    rows.retain(|_, r| r.len() >= 2);
    let mut above = f64::NEG_INFINITY;
    let mut out = Vec::new();
    for (row_y, x_labels) in rows {
        let mut cols: BTreeMap<i64, Vec<String>> = BTreeMap::new();
        for (x, y, text) in &texts {
            if *y > above && *y < row_y as f64 {
                cols.entry(*x as i64).or_default().push(text.clone());
            }
        }
        let y_labels = cols.into_values().max_by_key(Vec::len).unwrap_or_default();
        out.push((x_labels, y_labels));
        above = row_y as f64;
    }
    out
}

// at least two labels, all different.
fn labelled(labels: &[String]) -> bool {
    let mut d = labels.to_vec();
    d.sort();
    d.dedup();
    d.len() >= 2 && d.len() == labels.len()
}

// Asserts that `svg`, of `panels` panels, has labelled x and y axes in every panel.
fn assert_labelled(svg: &str, panels: usize, what: &str) {
    assert!(
        svg.contains("<svg") && svg.contains("in\""),
        "{what}: not a sized SVG"
    );
    let axes = axes(svg);
    assert_eq!(axes.len(), panels, "{what}: x axes {axes:?}");
    for (x, y) in &axes {
        assert!(
            labelled(x) && labelled(y),
            "{what}: x ticks {x:?}, y ticks {y:?}"
        );
    }
}

fn net() -> MorphNet {
    MorphNet::new(
        Scenario::RotatePlank,
        DesignBounds::uniform(0.5, 4.0),
        &[4],
        2,
    )
    .unwrap()
}

// a run of `method` ending at `loss` (its episodes descend to it from twice the value).
fn run(method: &str, loss: f64, episodes: usize) -> MethodRun {
    MethodRun {
        method: method.into(),
        p0: [1.0; 9],
        morph: [1.0; 9],
        initial_loss: 2.0 * loss,
        final_loss: loss,
        losses: (0..episodes)
            .map(|e| loss * (1.0 + 1.0 / (e + 1) as f64))
            .collect(),
        iterations: episodes,
        wall_time_s: 0.1,
        failed_episodes: 0,
        kept_start: None,
        control_starts: None,
    }
}

#[test]
fn experiment_figures_label_their_ticks_on_extreme_inputs() {
    let dir = crate::common::scratch_dir("figures_experiment");
    for kind in [ExperimentKind::Scatter, ExperimentKind::Curves] {
        for (case, values) in cases() {
            let spec = ExperimentSpec::new(kind, Scenario::RotatePlank, values.len(), 3);
            let mut r = results_header(&spec, &net(), "test-net");
            let methods: Vec<String> = r.method_names().iter().map(|m| m.to_string()).collect();
            r.outcomes = values
                .iter()
                .enumerate()
                .map(|(i, v)| TaskOutcome {
                    index: i,
                    features: Scenario::RotatePlank.default_task(),
                    runs: methods
                        .iter()
                        .enumerate()
                        .map(|(k, m)| run(m, v * (1.0 + 0.5 * k as f64 * (i % 2) as f64), 1))
                        .collect(),
                })
                .collect();
            let (_, files) = write_outputs(&dir, &r, SVG).unwrap();
            let name = format!("{}.svg", kind.name());
            assert!(
                !files
                    .iter()
                    .any(|f| f.extension().is_some_and(|e| e == "png"))
            );
            let svg = std::fs::read_to_string(dir.join(&name)).unwrap();
            assert_labelled(&svg, 1, &format!("{name}, {case}"));
        }
    }
}

#[test]
fn training_and_mapping_figures_label_their_ticks_on_extreme_inputs() {
    let dir = crate::common::scratch_dir("figures_training");
    for (case, values) in cases() {
        let rows: Vec<TrainRow> = values
            .iter()
            .enumerate()
            .map(|(task, v)| TrainRow {
                task,
                features: Scenario::RotatePlank.default_task(),
                p0: [1.0; 9],
                morph: [1.0; 9],
                first_loss: 2.0 * v,
                final_loss: *v,
                task_term: *v,
                admitted: true,
                net_mse: *v,
                buffer_len: task + 1,
                episodes: 3,
            })
            .collect();
        let model = dir.join("m.json");
        let (_, figures) =
            write_training_log(&model, Scenario::RotatePlank, &rows, SVG, true).unwrap();
        assert_eq!(figures, [dir.join("m.train.svg")]);
        let svg = std::fs::read_to_string(&figures[0]).unwrap();
        assert_labelled(&svg, 2, &format!("training figure, {case}"));
        assert!(svg.contains("interrupted"), "the title of a stopped run");
    }
    // The mapping of an untrained network: nearly equal predictions along the sweep.
    let n = net();
    let task = Scenario::RotatePlank.default_task();
    let sweep = sweep_feature(&n, &task, 0, 5).unwrap();
    let (_, figures) = write_mapping(&dir, &n, &task, &sweep, None, SVG).unwrap();
    let svg = std::fs::read_to_string(&figures[0]).unwrap();
    assert_labelled(&svg, 1, "mapping figure");
    // with ground truth whose three losses are all equal: the loss panel's ticks are labelled too.
    let point = |value: f64| TruthPoint {
        value,
        morph: [1.0; 9],
        loss: 500.0,
        loss_predicted: 500.0,
        loss_p1: 500.0,
        from: "p1".into(),
        episodes: 10,
    };
    let truth = TruthSweep {
        points: vec![point(-5.0), point(25.0)],
        search: truth_search(Scenario::RotatePlank),
    };
    let (_, figures) = write_mapping(&dir, &n, &task, &sweep, Some(&truth), SVG).unwrap();
    let svg = std::fs::read_to_string(&figures[0]).unwrap();
    assert_labelled(&svg, 2, "mapping figure with ground truth");
    for label in LOSS_LEGEND {
        assert!(svg.contains(label), "legend entry {label}");
    }
}

#[test]
fn the_loss_plot_labels_its_ticks_on_extreme_inputs() {
    for (case, values) in cases() {
        let mut log = EpisodeLog::new(Scenario::FlipBox);
        for (i, v) in values.iter().enumerate() {
            let terms = [("f_u", v / 10.0), ("f_touch", *v), ("f_flip", v / 2.0)];
            let morph = [1.0; 9];
            let record = EpisodeRecord {
                index: i,
                loss: *v,
                terms: &terms,
                morph: &morph,
                controls: &[],
                dl_dp: &morph,
            };
            log.push(&record).unwrap();
        }
        let svg = render_loss_plot_svg("flip-box test", &log).unwrap();
        assert_labelled(&svg, 2, &format!("loss plot, {case}"));
    }
}

#[test]
fn design_format_svg_writes_only_the_svg_and_pdf_is_refused_in_one_line() {
    let dir = crate::common::scratch_dir("figures_format");
    let out = dir.join("r.json");
    let design = |format: &str| {
        bin()
            .args(words(
                "design --scenario flip-box --max-iter 1 --quiet --format",
            ))
            .arg(format)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = design("svg");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("r.loss.svg").is_file() && !dir.join("r.loss.png").exists());
    let o = design("pdf");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--format") && err.contains("PDF") && err.contains("rsvg-convert"),
        "{err}"
    );
}
