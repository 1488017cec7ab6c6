//! `task2morph._core`: the Python extension module of task2morph (issue 22), on the headless
//! core. It mirrors the command line: every function takes the CLI's inputs, runs the same
//! library code as the CLI (for `design`, `train` and `experiment` the CLI's own argument
//! structs and functions) with the GIL released, and turns every error into a
//! `task2morph.Task2MorphError` carrying the CLI's one-line message. A panic is caught at the
//! boundary and raised as that error too.
//!
//! The Python package around it (`python/task2morph/__init__.py`) converts numpy arrays and
//! keyword arguments; this module takes and returns plain lists, strings and JSON text.

use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::Parser as _;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::json;

use task2morph::cli::{Cli, Commands, error_chain, usage_error_line};
use task2morph::morph::NUM_PARAMS;
use task2morph::task::{ControlInit, EpisodeObserver, EpisodeRecord, GradientMode, Scenario, Task};

pyo3::create_exception!(
    task2morph,
    Task2MorphError,
    pyo3::exceptions::PyValueError,
    "A task2morph input or run failed; the message is the command line's one-line error."
);

// the Python error of a library or CLI error: its one-line chain of causes.
fn to_py(e: &anyhow::Error) -> PyErr {
    Task2MorphError::new_err(error_chain(e))
}

// runs `f` with the GIL released; an error or a panic becomes a Task2MorphError.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> anyhow::Result<T> + Send) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(&e)),
        Err(panic) => Err(Task2MorphError::new_err(format!(
            "internal error (a panic; please report it): {}",
            panic_message(panic.as_ref())
        ))),
    }
}

// the text of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "no message".to_string()
    }
}

// parses `task2morph ARGV...`; a usage error is the CLI's one line (without "error: ").
fn parse(argv: &[String]) -> PyResult<Cli> {
    let full = std::iter::once("task2morph".to_string()).chain(argv.iter().cloned());
    Cli::try_parse_from(full).map_err(|e| {
        if e.use_stderr() {
            let line = usage_error_line(&e);
            Task2MorphError::new_err(line.trim_start_matches("error: ").to_string())
        } else {
            // --help or --version: the text is the "error".
            Task2MorphError::new_err(e.render().to_string())
        }
    })
}

/// The scenario table as JSON text: what `task2morph scenarios --json` prints (names, task
/// features with units and ranges, loss terms, default task, horizon, morphology bounds), and
/// each scenario's control-vector length `control_dim` at its default task.
#[pyfunction]
fn scenarios_json(py: Python<'_>) -> PyResult<String> {
    detached(py, || {
        let mut all = Vec::new();
        for s in Scenario::ALL {
            let scene = s.scene()?;
            let task = Task::new(s, &s.default_task())?;
            all.push(json!({
                "name": s.name(),
                "scene": s.scene_file(),
                "features": s.features().iter().map(|f| json!({
                    "name": f.name, "unit": f.unit, "description": f.description,
                    "range": [f.range.0, f.range.1],
                })).collect::<Vec<_>>(),
                "loss_terms": s.loss_terms().iter().map(|t| json!({
                    "name": t.name, "weight": t.weight, "description": t.description,
                })).collect::<Vec<_>>(),
                "default_task": s.default_task(),
                "horizon": scene.horizon,
                "sub_steps": scene.sub_steps,
                "morph_bounds": [scene.morph_bounds.0, scene.morph_bounds.1],
                "control_dim": task.control_dim(),
            }));
        }
        Ok(serde_json::to_string(&all)?)
    })
}

// the task of `eval`/`design`: scenario, features (None: the default task), scene file.
fn load_task(
    scenario: &str,
    task: Option<Vec<f64>>,
    scene: Option<PathBuf>,
) -> anyhow::Result<Task> {
    task2morph::cli::inputs::load_task(scenario, &task, &scene)
}

/// Controls: a list of numbers, or a spelling of `eval --controls` (`zeros`, `uniform:SEED`,
/// a JSON file, a result file of `design --out`).
#[derive(FromPyObject)]
enum Controls {
    /// The control vector a.
    Values(Vec<f64>),
    /// `zeros`, `uniform:SEED` or a file.
    Spec(String),
}

/// The loss terms as (name, value) pairs, and the gradients.
type EpisodeOut = (f64, Vec<(String, f64)>, Vec<f64>, Vec<f64>);

/// One episode (`task2morph eval --json`): `(loss, [(term, value)], dl_dmorph, dl_dcontrols)`
/// for the scenario's task features, the 9 morphology parameters and the controls.
#[pyfunction]
#[pyo3(signature = (scenario, task, morph, controls, scene=None))]
fn episode(
    py: Python<'_>,
    scenario: String,
    task: Option<Vec<f64>>,
    morph: Vec<f64>,
    controls: Controls,
    scene: Option<PathBuf>,
) -> PyResult<EpisodeOut> {
    detached(py, move || {
        let task = load_task(&scenario, task, scene)?;
        let p = task2morph::cli::inputs::parse_morph("morph", &morph)?;
        let a = match controls {
            Controls::Values(a) => a,
            Controls::Spec(s) => s
                .parse::<ControlInit>()?
                .generate(task.control_dim())
                .context("initialising the controls")?,
        };
        let ep = task.episode(&a, &p, GradientMode::Full)?;
        let terms = ep.terms.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        Ok((ep.loss, terms, ep.dl_dp.to_vec(), ep.dl_da))
    })
}

/// The network's prediction for a task (`eval --predict`): `(P, spread, members, model name)`;
/// `model` is a model file (default: the bundled ensemble).
#[pyfunction]
#[pyo3(signature = (scenario, task, model=None))]
fn predict(
    py: Python<'_>,
    scenario: String,
    task: Option<Vec<f64>>,
    model: Option<PathBuf>,
) -> PyResult<(Vec<f64>, Vec<f64>, usize, String)> {
    detached(py, move || {
        let s = Scenario::from_name(&scenario)?;
        let features = task.unwrap_or_else(|| s.default_task());
        s.check_features_finite(&features)?;
        let (net, name) = task2morph::net::model_for(s, model.as_deref())?;
        let (p, spread) = net.predict_spread(&features)?;
        Ok((p.to_vec(), spread.to_vec(), net.num_members(), name))
    })
}

// Calls a Python callback with every episode (and checks for Ctrl-C); an exception or a
// `False` return stops the run.
struct PyObserver {
    callback: Option<Py<PyAny>>,
    error: Option<PyErr>,
}

impl PyObserver {
    // the episode as a dict for the callback.
    fn call(&self, py: Python<'_>, ep: &EpisodeRecord<'_>) -> PyResult<bool> {
        py.check_signals()?;
        let Some(cb) = &self.callback else {
            return Ok(true);
        };
        let d = PyDict::new(py);
        d.set_item("index", ep.index)?;
        d.set_item("loss", ep.loss)?;
        let terms = PyDict::new(py);
        for (n, v) in ep.terms {
            terms.set_item(*n, *v)?;
        }
        d.set_item("terms", terms)?;
        d.set_item("morph", PyList::new(py, ep.morph.iter())?)?;
        d.set_item("dl_dmorph", PyList::new(py, ep.dl_dp.iter())?)?;
        d.set_item("controls", PyList::new(py, ep.controls.iter())?)?;
        let r = cb.bind(py).call1((d,))?;
        // Only an explicit False stops the run (None, the usual return, goes on).
        Ok(!r.is_instance_of::<pyo3::types::PyBool>() || r.is_truthy()?)
    }
}

impl EpisodeObserver for PyObserver {
    fn on_episode(&mut self, _task: &Task, ep: &EpisodeRecord<'_>) -> ControlFlow<()> {
        if self.error.is_some() {
            return ControlFlow::Break(());
        }
        match Python::attach(|py| self.call(py, ep)) {
            Ok(true) => ControlFlow::Continue(()),
            Ok(false) => ControlFlow::Break(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

/// A co-design run (`task2morph design ARGV`, without writing files): the text of the result
/// file `design --out` would write. `on_episode(dict)` is called after every episode
/// (`index`, `loss`, `terms`, `morph`, `dl_dmorph`, `controls`); returning `False` stops the run
/// at that episode, an exception stops it and is raised here.
#[pyfunction]
#[pyo3(signature = (argv, on_episode=None))]
fn design_json(
    py: Python<'_>,
    argv: Vec<String>,
    on_episode: Option<Py<PyAny>>,
) -> PyResult<String> {
    let mut full = vec!["design".to_string()];
    full.extend(argv.iter().cloned());
    // `--out` is required by the CLI but nothing is written here.
    full.extend(["--out".to_string(), "-".to_string(), "--quiet".to_string()]);
    let Some(Commands::Design(args)) = parse(&full)?.command else {
        return Err(Task2MorphError::new_err("not a design command line"));
    };
    let mut observer = PyObserver {
        callback: on_episode,
        error: None,
    };
    let text = detached(py, || {
        let mut prepared = task2morph::cli::design::prepare(&args)?;
        prepared.run.command = command_line("design", &argv);
        let result = prepared.run(&mut observer)?;
        prepared.result_json(&result)
    });
    if let Some(e) = observer.error.take() {
        return Err(e);
    }
    text
}

// the command line that makes the same run: `task2morph SUB ARGV...`, arguments with spaces
// quoted.
fn command_line(sub: &str, argv: &[String]) -> String {
    std::iter::once(format!("task2morph {sub}"))
        .chain(argv.iter().map(|a| {
            if a.contains(' ') {
                format!("{a:?}")
            } else {
                a.clone()
            }
        }))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs a command line of the CLI (`task2morph ARGV`: `train`, `experiment`, `refit`, `export`,
/// ...) exactly as the program does, with the GIL released; its messages go to stderr and
/// stdout as the program's do. `--help` raises with the help text.
#[pyfunction]
fn run_cli(py: Python<'_>, argv: Vec<String>) -> PyResult<()> {
    let cli = parse(&argv)?;
    if cli.command.is_none() {
        return Err(Task2MorphError::new_err(
            "a subcommand is needed (the studio is not part of the Python module)",
        ));
    }
    detached(py, move || task2morph::cli::run(cli))
}

/// Checks an `experiment curves|scatter ARGV` command line without running it (scenario, task
/// count, shard, schedule, methods, model file, writable `--out`) and returns the experiment as
/// JSON text: `kind`, `scenario`, `tasks` (with its default resolved), `seed`, `shard`.
#[pyfunction]
fn experiment_check(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut full = vec!["experiment".to_string()];
    full.extend(argv);
    let Some(Commands::Experiment(args)) = parse(&full)?.command else {
        return Err(Task2MorphError::new_err("not an experiment command line"));
    };
    detached(py, move || {
        let spec = task2morph::cli::experiment::spec_of(&args.which)?
            .context("only curves and scatter experiments can be checked")?;
        let run = match &args.which {
            task2morph::cli::experiment::Which::Curves(c) => &c.run,
            task2morph::cli::experiment::Which::Scatter(a) => a,
            _ => anyhow::bail!("only curves and scatter experiments can be checked"),
        };
        task2morph::net::model_for(spec.scenario, run.model.as_deref())?;
        task2morph::fs::check_dir_writable(&run.out)
            .with_context(|| format!("cannot write --out {}", run.out.display()))?;
        Ok(json!({
            "kind": spec.kind.name(),
            "scenario": spec.scenario.name(),
            "tasks": spec.tasks,
            "seed": spec.seed,
            "shard": spec.shard,
        })
        .to_string())
    })
}

/// Writes the finger of morphology `morph` as OBJ meshes plus a URDF into `out`
/// (`task2morph export`), within the scenario's P bounds or [lower, upper]; returns the URDF's
/// path.
#[pyfunction]
#[pyo3(signature = (morph, out, scenario=None, lower=0.5, upper=3.0))]
fn export(
    py: Python<'_>,
    morph: Vec<f64>,
    out: PathBuf,
    scenario: Option<String>,
    lower: f64,
    upper: f64,
) -> PyResult<String> {
    detached(py, move || {
        let p: [f64; NUM_PARAMS] = task2morph::cli::inputs::parse_morph("morph", &morph)?;
        let bounds = match &scenario {
            Some(name) => task2morph::train::scenario_bounds(Scenario::from_name(name)?)?,
            None => task2morph::morph::DesignBounds::uniform(lower, upper),
        };
        let lib = task2morph::morph::ComponentLibrary::default_library()?;
        let urdf = task2morph::morph::export::export_finger(&p, lib, &bounds, Path::new(&out))
            .with_context(|| format!("exporting to {}", out.display()))?;
        Ok(urdf.display().to_string())
    })
}

/// The extension module `task2morph._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Task2MorphError", m.py().get_type::<Task2MorphError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(scenarios_json, m)?)?;
    m.add_function(wrap_pyfunction!(episode, m)?)?;
    m.add_function(wrap_pyfunction!(predict, m)?)?;
    m.add_function(wrap_pyfunction!(design_json, m)?)?;
    m.add_function(wrap_pyfunction!(run_cli, m)?)?;
    m.add_function(wrap_pyfunction!(experiment_check, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    Ok(())
}
