"""task2morph from Python: the simulator's episodes with exact gradients, co-design runs,
Task2Morph's network, training, experiments and export, numpy in and out.

Every function mirrors a ``task2morph`` subcommand and runs the same library code (the Rust
extension ``task2morph._core``) with the GIL released, so two Python threads run two designs
on two cores. Every error is a :class:`Task2MorphError` (a ValueError) whose message is the
command line's one-line error, spoken in the function's keyword arguments; an unknown keyword
is a TypeError.

Functions
---------
scenarios
    The scenario table (features, loss terms, P bounds, control_dim).
episode
    One episode's loss, terms and exact gradients (``eval``).
design
    A co-design run (``design``), its result as a dict of arrays.
predict
    The network's morphology for a task or a batch of tasks (``eval --predict``).
train
    Task2Morph's online training (``train``).
refit
    An ensemble fitted offline on training logs (``refit``).
experiment
    An experiment: curves, scatter, paper, merge or mapping (``experiment``).
export
    A finger as OBJ meshes plus a URDF (``export``).
cli
    Any ``task2morph`` command line.

Examples
--------
>>> import task2morph
>>> r = task2morph.design("flip-box", [15, 0, 5, 5, 5], max_iter=20)
>>> r["loss"], r["best_morph"]
"""

from __future__ import annotations

import difflib
import json
import os
import re
import shlex
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import Task2MorphError

__all__ = [
    "Task2MorphError",
    "ExtrapolationWarning",
    "scenarios",
    "episode",
    "design",
    "predict",
    "train",
    "refit",
    "experiment",
    "export",
    "cli",
]

__version__ = _core.__version__

ArrayLike = Union[Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]

# The numeric fields of a result (``design``) that are arrays.
_ARRAY_FIELDS = (
    "task",
    "init_morph",
    "morph",
    "controls",
    "best_morph",
    "best_controls",
    "episode_losses",
    "prediction_spread",
)


class ExtrapolationWarning(UserWarning):
    """A task feature lies outside the range the network was trained on: the scene and the
    network extrapolate (the CLI's ``warning: ... extrapolating`` line)."""


# `'--max-iter <N>'`, `--force`: a flag in a CLI message.
_FLAG = re.compile(r"'--([a-z][a-z0-9-]*)(?: <[^>]*>)?'|--([a-z][a-z0-9-]*)(?: <[^>]*>)?")
# clap's message on a bad value.
_INVALID_VALUE = re.compile(r"invalid value '([^']*)' for '--([a-z][a-z0-9-]*)(?: <[^>]*>)?'")


def _pythonic(message: str, function: str, subcommand: Sequence[str], keywords: Dict[str, str]) -> str:
    """The CLI's one-line ``message`` in terms of ``function``'s keyword arguments:
    ``invalid value '-1' for '--max-iter <N>'`` is ``max_iter=-1 is invalid``, ``--force`` is
    ``force=True`` (a flag without a value), ``(see --help)`` names ``help(task2morph.FUNCTION)``.
    ``keywords`` maps a flag to its keyword where they differ (``object`` -> ``object_file``)."""
    try:
        booleans = {name for name, takes_value in _core.flags(list(subcommand)) if not takes_value}
    except Task2MorphError:  # an unknown subcommand: its message has no flags to translate
        booleans = set()

    def keyword(flag: str) -> str:
        return keywords.get(flag, flag.replace("-", "_"))

    def value(v: str) -> str:
        try:
            float(v)
            return v
        except ValueError:
            return repr(v)

    message = _INVALID_VALUE.sub(lambda m: f"{keyword(m[2])}={value(m[1])} is invalid", message)
    message = message.replace("(see --help)", f"(see help(task2morph.{function}))")

    def flag(m: "re.Match[str]") -> str:
        name = m[1] or m[2]
        return keyword(name) + ("=True" if name in booleans else "")

    return _FLAG.sub(flag, message)


def _check_keywords(function: str, subcommand: Sequence[str], options: Dict[str, Any]) -> None:
    """A TypeError, as Python raises it, for a keyword that is none of the subcommand's
    options (with the closest one)."""
    try:
        known = {name.replace("-", "_") for name, _ in _core.flags(list(subcommand))}
    except Task2MorphError:
        return  # an unknown subcommand: the command line's own error says which exist
    for key in options:
        if key.rstrip("_") not in known:
            close = difflib.get_close_matches(key, sorted(known), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise TypeError(f"{function}() got an unexpected keyword argument {key!r}{hint}")


def _run(function: str, argv: List[str], subcommand: Sequence[str], keywords: Dict[str, str]) -> None:
    """Runs the command line ``argv`` of a keyword API ``function``; its error speaks of the
    function's keyword arguments, not of flags."""
    try:
        _core.run_cli(argv)
    except Task2MorphError as e:
        raise Task2MorphError(_pythonic(str(e), function, subcommand, keywords)) from None


def _vec(name: str, x: Optional[ArrayLike]) -> Optional[List[float]]:
    """A 1-D float list of ``x`` (None stays None); a bad shape or type is a Task2MorphError."""
    if x is None:
        return None
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise Task2MorphError(f"{name} must be numbers: {e}") from None
    if a.ndim != 1:
        raise Task2MorphError(f"{name} must be a 1-D sequence of numbers, got shape {a.shape}")
    return a.tolist()


def _number(v: Any) -> str:
    """A number as the command line spells it (floats round-trip exactly)."""
    if isinstance(v, (bool, np.bool_)):
        raise Task2MorphError(f"expected a number, got {v!r}")
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def _flags(options: Dict[str, Any]) -> List[str]:
    """Keyword arguments as command-line flags: ``max_iter=20`` is ``--max-iter=20`` (so a
    negative value is never taken for a flag), ``True`` a bare flag, ``None`` and ``False``
    nothing, a sequence comma separated."""
    argv: List[str] = []
    for key, v in options.items():
        if v is None or v is False:
            continue
        flag = "--" + key.rstrip("_").replace("_", "-")
        if v is True:
            argv.append(flag)
        elif isinstance(v, (list, tuple, np.ndarray)):
            argv.append(flag + "=" + ",".join(x if isinstance(x, str) else _number(x) for x in v))
        elif isinstance(v, (int, float, np.integer, np.floating)):
            argv.append(flag + "=" + _number(v))
        else:
            argv.append(flag + "=" + (os.fspath(v) if isinstance(v, os.PathLike) else str(v)))
    return argv


def scenarios() -> List[Dict[str, Any]]:
    """The scenarios, as ``task2morph scenarios --json`` lists them.

    Returns
    -------
    list of dict
        Per scenario its ``name``, ``features`` (name, unit, description, range),
        ``loss_terms`` (name, weight, description), ``default_task``, ``horizon``,
        ``sub_steps``, ``morph_bounds`` (the P bounds), ``morph_params``, ``control_dim`` (the
        length of a control vector), ``max_iter`` (the design budget) and ``schedule`` (of its
        task2morph runs: ``"two-starts"`` or ``"cross"``).
    """
    return json.loads(_core.scenarios_json())


def episode(
    scenario: str,
    task: Optional[ArrayLike],
    morph: ArrayLike,
    controls: Union[ArrayLike, str],
    scene: Optional[PathLike] = None,
    object_file: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """One episode and its exact backward pass (``task2morph eval --json``).

    A feature outside its range warns with :class:`ExtrapolationWarning` (the CLI's
    ``warning: ... extrapolating`` line).

    Parameters
    ----------
    scenario : str
        A scenario name (see :func:`scenarios`).
    task : array_like or None
        The task features (None: the scenario's default task).
    morph : array_like, shape (9,)
        The morphology parameters P.
    controls : array_like, shape (control_dim,), or str
        The controls a in [-1, 1], or ``"zeros"``, ``"uniform:SEED"``, a controls or result
        file.
    scene : path, optional
        A scene file replacing the embedded one (``--scene``).
    object_file : path, optional
        A convex OBJ mesh replacing the scene's movable object (``--object``).

    Returns
    -------
    dict
        ``loss`` (float), ``terms`` (dict of the unweighted loss terms), ``dl_dmorph``
        (shape (9,)), ``dl_dcontrols`` (shape (control_dim,)) and ``warnings`` (list of str:
        the design check's, as ``eval`` prints them).
    """
    a: Union[List[float], str]
    a = controls if isinstance(controls, str) else _vec("controls", controls)  # type: ignore[assignment]
    loss, terms, dl_dp, dl_da, design_warnings, extrapolated = _core.episode(
        scenario,
        _vec("task", task),
        _vec("morph", morph),
        a,
        None if scene is None else os.fspath(scene),
        None if object_file is None else os.fspath(object_file),
    )
    for w in extrapolated:
        warnings.warn(w, ExtrapolationWarning, stacklevel=2)
    return {
        "loss": loss,
        "terms": dict(terms),
        "dl_dmorph": np.asarray(dl_dp),
        "dl_dcontrols": np.asarray(dl_da),
        "warnings": list(design_warnings),
    }


# design()'s keywords that are not the flag's name.
_DESIGN_KEYWORDS = {"object": "object_file", "from": "from_result"}


def design(
    scenario: Optional[str],
    task: Optional[ArrayLike] = None,
    method: str = "diffhand",
    max_iter: Optional[int] = None,
    seed: int = 1,
    model: Optional[PathLike] = None,
    on_episode: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
    *,
    controls: Optional[str] = None,
    init_morph: Optional[ArrayLike] = None,
    scene: Optional[PathLike] = None,
    object_file: Optional[PathLike] = None,
    from_result: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """A co-design run (``task2morph design``) with the same options and defaults, without
    writing files.

    Parameters
    ----------
    scenario : str or None
        A scenario name (see :func:`scenarios`); None only with ``from_result``.
    task : array_like, optional
        The task features (default: the scenario's default task).
    method : str
        ``"diffhand"`` (co-design from P = 1, the default), ``"diffhand-f"`` (P frozen at 1),
        ``"task2morph"`` (co-design from the network's prediction), ``"task2morph-f"``
        (controls only, P frozen at the prediction) or ``"schedule-p1"`` (task2morph's
        schedule from P = 1).
    max_iter : int, optional
        The L-BFGS-B iteration cap (default: the scenario's design budget).
    seed : int
        The control start: 0 is zeros, otherwise uniform in [-0.5, 0.5] from this seed.
    model : path, optional
        The task-to-morphology model of the task2morph methods (default: the bundled one).
    on_episode : callable, optional
        Called after every episode with a dict (``index``, ``loss``, ``terms``, ``morph``,
        ``dl_dmorph``, ``controls``, arrays as numpy); returning ``False`` stops the run there
        (stop reason ``Cancelled``), an exception stops it and is raised. Ctrl-C stops it too
        (KeyboardInterrupt).
    controls : str, optional
        The control start instead of ``seed``: ``"zeros"``, ``"uniform:SEED"`` or a JSON file.
    init_morph : array_like, shape (9,), optional
        The initial (diffhand) or frozen (diffhand-f) morphology (default: all ones).
    scene : path, optional
        A scene file replacing the embedded one.
    object_file : path, optional
        A convex OBJ mesh replacing the scene's movable object (``--object``).
    from_result : path, optional
        Re-runs the run recorded in this result file of ``design --out``.

    Returns
    -------
    dict
        The fields of the JSON file ``design --out`` writes (``loss``, ``best_loss``,
        ``stop_reason``, ``run``, ...), the numeric lists as arrays: ``task``, ``init_morph``,
        ``morph`` and ``best_morph`` (shape (9,)), ``controls`` and ``best_controls`` (shape
        (control_dim,)), ``episode_losses`` (shape (episodes,)), ``prediction_spread``.
    """
    cb = None
    if on_episode is not None:
        user = on_episode

        def cb(ep: Dict[str, Any]) -> Optional[bool]:
            for k in ("morph", "dl_dmorph", "controls"):
                ep[k] = np.asarray(ep[k])
            return user(ep)

    argv = _flags(
        {
            "scenario": scenario,
            "task": _vec("task", task),
            "method": None if from_result is not None else method,
            "model": model,
            "init_morph": _vec("init_morph", init_morph),
            "max_iter": max_iter,
            "seed": None if from_result is not None else seed,
            "controls": controls,
            "scene": scene,
            "object": object_file,
            "from": from_result,
        }
    )
    try:
        text = _core.design_json(argv, cb)
    except Task2MorphError as e:
        raise Task2MorphError(_pythonic(str(e), "design", ["design"], _DESIGN_KEYWORDS)) from None
    result = json.loads(text)
    for k in _ARRAY_FIELDS:
        if result.get(k) is not None:
            result[k] = np.asarray(result[k], dtype=np.float64)
    return result


def predict(
    scenario: str, task: Optional[ArrayLike] = None, model: Optional[PathLike] = None
) -> Dict[str, Any]:
    """The task-to-morphology network's prediction (``eval --predict``).

    Parameters
    ----------
    scenario : str
        A scenario name (see :func:`scenarios`).
    task : array_like, shape (k,) or (n, k), optional
        The task features, or a batch of n tasks one per row (default: the default task).
    model : path, optional
        A model file of :func:`train` or :func:`refit` (default: the bundled ensemble).

    Returns
    -------
    dict
        ``morph`` (P, the ensemble's mean: shape (9,), or (n, 9) for a batch), ``spread``
        (the members' standard deviation, same shape), ``members`` (int) and ``model`` (its
        file or bundled name).
    """
    path = None if model is None else os.fspath(model)
    if task is not None and np.ndim(task) == 2:
        rows = [_core.predict(scenario, _vec(f"task[{i}]", t), path) for i, t in enumerate(np.asarray(task))]
        if not rows:
            raise Task2MorphError("task: a batch needs at least one row, got shape (0, k)")
        _, _, members, name = rows[0]
        return {
            "morph": np.array([r[0] for r in rows]),
            "spread": np.array([r[1] for r in rows]),
            "members": members,
            "model": name,
        }
    p, spread, members, name = _core.predict(scenario, _vec("task", task), path)
    return {"morph": np.asarray(p), "spread": np.asarray(spread), "members": members, "model": name}


def cli(argv: Union[str, Sequence[PathLike]]) -> None:
    """Runs a ``task2morph`` command line exactly as the program does; its messages go to
    stderr.

    Parameters
    ----------
    argv : sequence of str, or str
        The arguments after ``task2morph`` (``["train", "--scenario", "flip-box", ...]``); a
        string is split as a shell splits it (``"scenarios --json"``).

    Returns
    -------
    None

    Raises
    ------
    Task2MorphError
        With the command line's one-line error.
    """
    args = shlex.split(argv) if isinstance(argv, str) else [os.fspath(a) for a in argv]
    _core.run_cli(args)


def train(scenario: str, out: PathLike, *, quiet: bool = True, **options: Any) -> Dict[str, str]:
    """Task2Morph's online training (``task2morph train``); writes the model file ``out`` and
    its log beside it, as the CLI does.

    Parameters
    ----------
    scenario : str
        A scenario name (see :func:`scenarios`).
    out : path
        The model file to write.
    quiet : bool
        No progress bar (default True).
    **options
        ``train``'s options as keyword arguments: ``tasks=150, seed=1, recipe="paper",
        max_iter=100, checkpoint=DIR, resume=DIR, hidden=[32, 32], force=True, ...``; an
        unknown keyword is a TypeError.

    Returns
    -------
    dict
        The paths written: ``model``, ``log_csv``, ``log_png``.
    """
    _check_keywords("train", ["train"], options)
    _run("train", ["train"] + _flags({"scenario": scenario, "out": out, "quiet": quiet, **options}),
         ["train"], {})
    out = Path(out)
    return {
        "model": str(out),
        "log_csv": str(out.with_suffix(".train.csv")),
        "log_png": str(out.with_suffix(".train.png")),
    }


def refit(scenario: str, from_: Union[PathLike, Sequence[PathLike]], out: PathLike, **options: Any) -> str:
    """Fits an ensemble offline on training logs (``task2morph refit``).

    Parameters
    ----------
    scenario : str
        A scenario name (see :func:`scenarios`).
    from_ : path or sequence of paths
        The training logs (``--from``).
    out : path
        The model file to write.
    **options
        ``refit``'s options as keyword arguments (``admission="relative:0.5"``,
        ``force=True``, ...); an unknown keyword is a TypeError.

    Returns
    -------
    str
        ``out``.
    """
    _check_keywords("refit", ["refit"], options)
    logs = [from_] if isinstance(from_, (str, os.PathLike)) else list(from_)
    _run("refit", ["refit", "--scenario", scenario] + [f"--from={os.fspath(p)}" for p in logs]
         + _flags({"out": out, **options}), ["refit"], {"from": "from_"})
    return os.fspath(out)


def experiment(
    which: str,
    *,
    out: PathLike,
    dirs: Optional[Sequence[PathLike]] = None,
    quiet: bool = True,
    **options: Any,
) -> Optional[Dict[str, Any]]:
    """An experiment (``task2morph experiment curves|scatter|paper|merge|mapping``); writes
    exactly the CLI's files into ``out``.

    Parameters
    ----------
    which : str
        ``"curves"``, ``"scatter"``, ``"paper"``, ``"merge"`` or ``"mapping"``.
    out : path
        The output directory.
    dirs : sequence of paths, optional
        ``merge``'s shard directories.
    quiet : bool
        No progress bar (default True; not for ``merge``).
    **options
        The experiment's options as keyword arguments (``scenario="flip-box", tasks=20,
        seed=3, shard="0/2", methods=[...], max_iter=..., model=..., resume=True``); an
        unknown keyword is a TypeError.

    Returns
    -------
    dict or None
        The experiment's ``summary.json`` when it wrote one (not for a shard, ``paper`` or
        ``mapping``).
    """
    _check_keywords("experiment", ["experiment", which], options)
    argv = ["experiment", which] + [os.fspath(d) for d in (dirs or [])]
    flags = {"out": out, **options}
    if which != "merge":
        flags["quiet"] = quiet
    _run("experiment", argv + _flags(flags), ["experiment", which], {})
    summary = Path(out) / "summary.json"
    if which in ("curves", "scatter", "merge") and options.get("shard") is None and summary.exists():
        with open(summary) as f:
            return json.load(f)
    return None


def export(
    morph: ArrayLike,
    out_dir: PathLike,
    scenario: Optional[str] = None,
    lower: float = 0.5,
    upper: float = 3.0,
    force: bool = False,
) -> str:
    """Writes the finger of a morphology as OBJ meshes plus a URDF (``task2morph export``).

    Parameters
    ----------
    morph : array_like, shape (9,)
        The morphology parameters P.
    out_dir : path
        The directory to write into.
    scenario : str, optional
        Checks ``morph`` against this scenario's P bounds (default: ``[lower, upper]``).
    lower, upper : float
        The P bounds without ``scenario``.
    force : bool
        Replace a previous export in ``out_dir`` (refused otherwise, as by the CLI).

    Returns
    -------
    str
        The URDF's path.
    """
    return _core.export(_vec("morph", morph), os.fspath(out_dir), scenario, lower, upper, force)
