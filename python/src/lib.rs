//! `task2morph._core`: the Python extension module of task2morph (issue 22), on the headless
//! core. It mirrors the command line: every function takes the CLI's inputs, runs the same
//! library code as the CLI (for `design`, `train` and `experiment` the CLI's own argument
//! structs and functions) with the GIL released, and turns every error into a
//! `task2morph.Task2MorphError` carrying the CLI's one-line message. A panic is caught at the
//! boundary and raised as that error too.
//!
//! The Python package around it (`python/task2morph/__init__.py`) converts numpy arrays and
//! keyword arguments; this module takes positional arguments and returns plain lists, strings
//! and JSON text.
//!
//! PyO3 is used without its `macros` feature: its proc-macro crates would turn on syn features
//! that the headless core's build does not have, and with them every crate built by a proc
//! macro (serde, clap, thiserror, ...) and the core itself would be compiled a second time for
//! the extension. The functions are closures ([`PyCFunction::new_closure`]) and the module is
//! made by hand in `PyInit__core`.

use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::{CommandFactory as _, Parser as _};
use pyo3::BoundObject as _;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyCFunction, PyDict, PyList, PyTuple, PyType};
use serde_json::json;

use task2morph::cli::{Cli, Commands, error_chain, usage_error_line};
use task2morph::morph::NUM_PARAMS;
use task2morph::task::check_task_design;
use task2morph::task::{ControlInit, EpisodeObserver, EpisodeRecord, GradientMode, Scenario, Task};

// `task2morph.Task2MorphError`, a ValueError, made when the module is imported.
static ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

// the exception type (made on first use).
fn error_type(py: Python<'_>) -> PyResult<&Py<PyType>> {
    ERROR.get_or_try_init(py, || {
        PyErr::new_type(
            py,
            c"task2morph.Task2MorphError",
            Some(c"A task2morph input or run failed; the message is the command line's one-line error."),
            Some(&py.get_type::<pyo3::exceptions::PyValueError>()),
            None,
        )
    })
}

// a Task2MorphError with `msg`.
fn error(msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    Python::attach(|py| match error_type(py) {
        Ok(t) => PyErr::from_type(t.bind(py).clone(), msg),
        Err(e) => e,
    })
}

// the Python error of a library or CLI error: its one-line chain of causes.
fn to_py(e: &anyhow::Error) -> PyErr {
    error(error_chain(e))
}

// runs `f` with the GIL released; an error or a panic becomes a Task2MorphError.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> anyhow::Result<T> + Send) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(&e)),
        Err(panic) => Err(error(format!(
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
            error(line.trim_start_matches("error: ").to_string())
        } else {
            // --help or --version: the text is the "error".
            error(e.render().to_string())
        }
    })
}

/// The scenario table as JSON text: what `task2morph scenarios --json` prints (names, task
/// features with units and ranges, loss terms, default task, horizon, morphology bounds), and
/// each scenario's control-vector length `control_dim` at its default task.
fn scenarios_json(py: Python<'_>) -> PyResult<String> {
    detached(py, || {
        // one function with the CLI's table: whatever the registry lists, Python lists
        // (its test-only scenario is checked there: `cli::scenarios` tests).
        let all = Scenario::ALL
            .into_iter()
            .map(task2morph::cli::scenario_json)
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(serde_json::to_string(&all)?)
    })
}

// the task of `eval`/`design`: scenario, features (None: the default task), scene file, and a
// convex OBJ replacing the scene's movable object (`--object`); with the sentences on features
// outside their ranges (not printed: Python warns with them).
fn load_task(
    scenario: &str,
    task: Option<Vec<f64>>,
    scene: Option<PathBuf>,
    object: Option<PathBuf>,
) -> anyhow::Result<(Task, Vec<String>)> {
    task2morph::cli::load_task_quiet(scenario, &task, &scene, &object)
}

/// Controls: a list of numbers, or a spelling of `eval --controls` (`zeros`, `uniform:SEED`,
/// a JSON file, a result file of `design --out`).
enum Controls {
    /// The control vector a.
    Values(Vec<f64>),
    /// `zeros`, `uniform:SEED` or a file.
    Spec(String),
}

/// The loss, the loss terms as (name, value) pairs, the gradients, the design check's warnings
/// and the sentences on task features outside their ranges.
type EpisodeOut = (
    f64,
    Vec<(String, f64)>,
    Vec<f64>,
    Vec<f64>,
    Vec<String>,
    Vec<String>,
);

/// One episode (`task2morph eval --json`): `(loss, [(term, value)], dl_dmorph, dl_dcontrols,
/// warnings, extrapolated)` for the scenario's task features, the 9 morphology parameters and
/// the controls (and, when `object` is given, its convex OBJ as the movable object, as
/// `eval --object`); `warnings` are the design check's (`eval --json`'s `warnings`),
/// `extrapolated` the features outside their ranges.
fn episode(
    py: Python<'_>,
    scenario: String,
    task: Option<Vec<f64>>,
    morph: Vec<f64>,
    controls: Controls,
    scene: Option<PathBuf>,
    object: Option<PathBuf>,
) -> PyResult<EpisodeOut> {
    detached(py, move || {
        let (task, extrapolated) = load_task(&scenario, task, scene, object)?;
        let p = task2morph::cli::parse_morph("morph", &morph)?;
        let a = match controls {
            Controls::Values(a) => a,
            Controls::Spec(s) => s
                .parse::<ControlInit>()?
                .generate(task.control_dim())
                .context("initialising the controls")?,
        };
        let ep = task.episode(&a, &p, GradientMode::Full)?;
        let terms = ep.terms.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        let warnings = check_task_design(&task, &p)?
            .iter()
            .map(ToString::to_string)
            .collect();
        Ok((
            ep.loss,
            terms,
            ep.dl_dp.to_vec(),
            ep.dl_da,
            warnings,
            extrapolated,
        ))
    })
}

/// The network's prediction for a task (`eval --predict`): `(P, spread, members, model name)`;
/// `model` is a model file (default: the bundled ensemble).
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
        return Err(error("not a design command line"));
    };
    let mut observer = PyObserver {
        callback: on_episode,
        error: None,
    };
    let text = detached(py, || {
        let mut prepared = task2morph::cli::prepare_design(&args)?;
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
fn run_cli(py: Python<'_>, argv: Vec<String>) -> PyResult<()> {
    let cli = parse(&argv)?;
    if cli.command.is_none() {
        return Err(error(
            "a subcommand is needed (the studio is not part of the Python module)",
        ));
    }
    detached(py, move || task2morph::cli::run(cli))
}

/// Checks an `experiment curves|scatter ARGV` command line without running it (scenario, task
/// count, shard, schedule, methods, model file, writable `--out`) and returns the experiment as
/// JSON text: `kind`, `scenario`, `tasks` (with its default resolved), `seed`, `shard`.
fn experiment_check(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut full = vec!["experiment".to_string()];
    full.extend(argv);
    let Some(Commands::Experiment(args)) = parse(&full)?.command else {
        return Err(error("not an experiment command line"));
    };
    detached(py, move || {
        let spec = task2morph::cli::experiment_spec(&args.which)?
            .context("only curves and scatter experiments can be checked")?;
        let run = match &args.which {
            task2morph::cli::Which::Curves(c) => &c.run,
            task2morph::cli::Which::Scatter(s) => &s.run,
            _ => anyhow::bail!("only curves and scatter experiments can be checked"),
        };
        let (net, _) = task2morph::net::model_for(spec.scenario, run.model.as_deref())?;
        task2morph::experiment::check_spec(&spec, &net)?;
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

/// Checks a `train ARGV` command line without running it (every setting, a writable `--out`)
/// and returns the settings' scenario and task count as JSON text.
fn train_check(py: Python<'_>, argv: Vec<String>) -> PyResult<String> {
    let mut full = vec!["train".to_string()];
    full.extend(argv);
    let Some(Commands::Train(args)) = parse(&full)?.command else {
        return Err(error("not a train command line"));
    };
    detached(py, move || {
        let options = args.options()?;
        // (a sweep always names --out; resuming from a checkpoint alone is the CLI's)
        let out = args
            .out
            .as_deref()
            .context("train needs --out here (the model file)")?;
        task2morph::fs::check_writable(out)
            .with_context(|| format!("cannot write {}", out.display()))?;
        Ok(json!({"scenario": options.scenario()?.name(), "tasks": options.tasks}).to_string())
    })
}

/// Writes the finger of morphology `morph` as OBJ meshes plus a URDF into `out`
/// (`task2morph export`), within the scenario's P bounds or [lower, upper]; returns the URDF's
/// path. A previous export in `out` is refused unless `force`, as by the CLI.
fn export(
    py: Python<'_>,
    morph: Vec<f64>,
    out: PathBuf,
    scenario: Option<String>,
    (lower, upper): (f64, f64),
    force: bool,
) -> PyResult<String> {
    detached(py, move || {
        let p: [f64; NUM_PARAMS] = task2morph::cli::parse_morph("morph", &morph)?;
        task2morph::cli::check_output_dir("out", &out, &["finger.urdf"], force)?;
        let bounds = match &scenario {
            Some(name) => task2morph::train::scenario_bounds(Scenario::from_name(name)?)?,
            None => task2morph::morph::DesignBounds::uniform(lower, upper),
        };
        let lib = task2morph::morph::ComponentLibrary::default_library()?;
        let urdf = task2morph::morph::export_finger(&p, lib, &bounds, Path::new(&out))
            .with_context(|| format!("exporting to {}", out.display()))?;
        Ok(urdf.display().to_string())
    })
}

/// The long options of a subcommand (`["experiment", "curves"]`) as `(name, takes_value)`
/// pairs, without `help`: the keyword arguments the Python functions accept for it.
fn flags(argv: Vec<String>) -> PyResult<Vec<(String, bool)>> {
    let mut cmd = Cli::command();
    cmd.build();
    let mut cur = &cmd;
    for name in &argv {
        cur = cur
            .find_subcommand(name)
            .ok_or_else(|| error(format!("no subcommand {name:?}")))?;
    }
    Ok(cur
        .get_arguments()
        .filter_map(|a| {
            let long = a.get_long()?;
            (long != "help").then(|| (long.to_string(), a.get_action().takes_values()))
        })
        .collect())
}

// positional argument `i` of a call: `None` when missing or Python's None.
fn arg<'py, T>(args: &Bound<'py, PyTuple>, i: usize) -> PyResult<Option<T>>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    match args.get_item(i) {
        Ok(v) if !v.is_none() => v.extract::<T>().map(Some).map_err(Into::into),
        _ => Ok(None),
    }
}

// positional argument `i`, required.
fn req<'py, T>(args: &Bound<'py, PyTuple>, i: usize, name: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    arg(args, i)?.ok_or_else(|| {
        pyo3::exceptions::PyTypeError::new_err(format!("missing argument {i} ({name})"))
    })
}

// a Python object of a Rust value.
fn obj<'py, T: IntoPyObject<'py>>(py: Python<'py>, v: T) -> PyResult<Py<PyAny>>
where
    T::Error: Into<PyErr>,
{
    v.into_pyobject(py)
        .map(|b| b.into_any().unbind())
        .map_err(Into::into)
}

// the controls argument: a string spelling or a sequence of numbers.
fn controls_arg(args: &Bound<'_, PyTuple>, i: usize) -> PyResult<Controls> {
    let v = args.get_item(i)?;
    if let Ok(s) = v.extract::<String>() {
        return Ok(Controls::Spec(s));
    }
    Ok(Controls::Values(v.extract::<Vec<f64>>()?))
}

type Call = fn(&Bound<'_, PyTuple>) -> PyResult<Py<PyAny>>;

// (name, doc, the call) of every function of the module; the arguments are positional.
const FUNCTIONS: &[(&std::ffi::CStr, &std::ffi::CStr, Call)] = &[
    (
        c"scenarios_json",
        c"scenarios_json() -> str: the scenario table as JSON text.",
        |a| obj(a.py(), scenarios_json(a.py())?),
    ),
    (
        c"episode",
        c"episode(scenario, task, morph, controls, scene, object) -> (loss, terms, dl_dmorph, dl_dcontrols, warnings, extrapolated)",
        |a| {
            let out = episode(
                a.py(),
                req(a, 0, "scenario")?,
                arg(a, 1)?,
                req(a, 2, "morph")?,
                controls_arg(a, 3)?,
                arg(a, 4)?,
                arg(a, 5)?,
            )?;
            obj(a.py(), out)
        },
    ),
    (
        c"predict",
        c"predict(scenario, task, model) -> (P, spread, members, model name)",
        |a| {
            let out = predict(a.py(), req(a, 0, "scenario")?, arg(a, 1)?, arg(a, 2)?)?;
            obj(a.py(), out)
        },
    ),
    (
        c"design_json",
        c"design_json(argv, on_episode) -> str: the result file's text of `design ARGV`.",
        |a| {
            let cb: Option<Bound<'_, PyAny>> = arg(a, 1)?;
            let out = design_json(a.py(), req(a, 0, "argv")?, cb.map(Bound::unbind))?;
            obj(a.py(), out)
        },
    ),
    (
        c"run_cli",
        c"run_cli(argv): runs `task2morph ARGV`.",
        |a| {
            run_cli(a.py(), req(a, 0, "argv")?)?;
            Ok(a.py().None())
        },
    ),
    (
        c"experiment_check",
        c"experiment_check(argv) -> str: checks `experiment ARGV` without running it.",
        |a| obj(a.py(), experiment_check(a.py(), req(a, 0, "argv")?)?),
    ),
    (
        c"train_check",
        c"train_check(argv) -> str: checks `train ARGV` without running it.",
        |a| obj(a.py(), train_check(a.py(), req(a, 0, "argv")?)?),
    ),
    (
        c"flags",
        c"flags(subcommand) -> [(long, takes_value)]: the long options of a subcommand.",
        |a| obj(a.py(), flags(req(a, 0, "subcommand")?)?),
    ),
    (
        c"export",
        c"export(morph, out, scenario, lower, upper, force) -> str: the URDF's path.",
        |a| {
            let out = export(
                a.py(),
                req(a, 0, "morph")?,
                req(a, 1, "out")?,
                arg(a, 2)?,
                (arg(a, 3)?.unwrap_or(0.5), arg(a, 4)?.unwrap_or(3.0)),
                arg(a, 5)?.unwrap_or(false),
            )?;
            obj(a.py(), out)
        },
    ),
];

// The module's definition (CPython keeps a pointer to it for the life of the process).
static mut MODULE_DEF: pyo3::ffi::PyModuleDef = pyo3::ffi::PyModuleDef {
    m_base: pyo3::ffi::PyModuleDef_HEAD_INIT,
    m_name: c"task2morph._core".as_ptr(),
    m_doc: c"The task2morph extension module (see the task2morph package).".as_ptr(),
    m_size: -1,
    m_methods: std::ptr::null_mut(),
    m_slots: std::ptr::null_mut(),
    m_traverse: None,
    m_clear: None,
    m_free: None,
};

// the module object with its functions, exception type and version.
fn make_module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    // SAFETY: the definition is a static that outlives the module; CPython initialises its
    // base once, here, with the GIL held.
    let ptr = unsafe { pyo3::ffi::PyModule_Create(&raw mut MODULE_DEF) };
    // SAFETY: a new reference (or null with an exception set).
    let m = unsafe { Bound::from_owned_ptr_or_err(py, ptr)? }.cast_into::<PyModule>()?;
    m.add("Task2MorphError", error_type(py)?.clone_ref(py))?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    for &(name, doc, call) in FUNCTIONS {
        let f =
            PyCFunction::new_closure(py, Some(name), Some(doc), move |args, _kwargs| call(args))?;
        m.add(name.to_str().unwrap_or("?"), f)?;
    }
    Ok(m)
}

/// The entry point CPython calls on `import task2morph._core` (single-phase initialisation).
///
/// # Safety
///
/// Called by the interpreter only, with the GIL held.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn PyInit__core() -> *mut pyo3::ffi::PyObject {
    // SAFETY: CPython holds the GIL while it initialises an extension module.
    let py = unsafe { Python::assume_attached() };
    match catch_unwind(AssertUnwindSafe(|| make_module(py))) {
        Ok(Ok(m)) => m.into_ptr(),
        Ok(Err(e)) => {
            e.restore(py);
            std::ptr::null_mut()
        }
        Err(_) => {
            pyo3::exceptions::PySystemError::new_err("task2morph._core: a panic during import")
                .restore(py);
            std::ptr::null_mut()
        }
    }
}
