"""task2morph from Python: the simulator's episodes with exact gradients, co-design runs,
Task2Morph's network, training, experiments and export, numpy in and out.

Every function mirrors a ``task2morph`` subcommand and runs the same library code (the Rust
extension ``task2morph._core``) with the GIL released, so two Python threads run two designs
on two cores. Every error is a :class:`Task2MorphError` whose message is the command line's
one-line error.

    >>> import task2morph
    >>> r = task2morph.design("flip-box", [15, 0, 5, 5, 5], max_iter=20)
    >>> r["loss"], r["best_morph"]
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import Task2MorphError

__all__ = [
    "Task2MorphError",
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
    """The scenarios (``task2morph scenarios --json``): per scenario its ``name``, ``features``
    (name, unit, description, range), ``loss_terms`` (name, weight, description),
    ``default_task``, ``horizon``, ``sub_steps``, ``morph_bounds`` (the P bounds) and
    ``control_dim`` (the length of a control vector)."""
    return json.loads(_core.scenarios_json())


def episode(
    scenario: str,
    task: Optional[ArrayLike],
    morph: ArrayLike,
    controls: Union[ArrayLike, str],
    scene: Optional[PathLike] = None,
    object_file: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """One episode (``task2morph eval --json``): the forward simulation of task features
    ``task`` (None: the scenario's default task), morphology ``morph`` (9 values P) and
    controls ``controls`` (``control_dim`` values a in [-1, 1], or ``"zeros"``,
    ``"uniform:SEED"``, a controls or result file), and its exact backward pass.
    ``object_file`` is a convex OBJ mesh replacing the scene's movable object (``--object``).

    Returns ``loss`` (float), ``terms`` (dict of the unweighted loss terms), ``dl_dmorph``
    (shape (9,)) and ``dl_dcontrols`` (shape (control_dim,)).
    """
    a: Union[List[float], str]
    a = controls if isinstance(controls, str) else _vec("controls", controls)  # type: ignore[assignment]
    loss, terms, dl_dp, dl_da = _core.episode(
        scenario,
        _vec("task", task),
        _vec("morph", morph),
        a,
        None if scene is None else os.fspath(scene),
        None if object_file is None else os.fspath(object_file),
    )
    return {
        "loss": loss,
        "terms": dict(terms),
        "dl_dmorph": np.asarray(dl_dp),
        "dl_dcontrols": np.asarray(dl_da),
    }


def design(
    scenario: Optional[str] = None,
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
    """A co-design run (``task2morph design``), with the same options and defaults, without
    writing files. Returns the fields of the JSON file ``design --out`` writes (``loss``,
    ``best_loss``, ``best_morph``, ``best_controls``, ``episode_losses``, ``run``, ...) as a
    dict.

    ``on_episode(ep)`` is called after every episode with a dict (``index``, ``loss``,
    ``terms``, ``morph``, ``dl_dmorph``, ``controls``, arrays as numpy); returning ``False``
    stops the run there (stop reason ``Cancelled``), an exception stops it and is raised.
    Ctrl-C stops it too (KeyboardInterrupt). ``from_result`` re-runs a result file;
    ``object_file`` is a convex OBJ mesh replacing the scene's movable object (``--object``).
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
    return json.loads(_core.design_json(argv, cb))


def predict(
    scenario: str, task: Optional[ArrayLike] = None, model: Optional[PathLike] = None
) -> Dict[str, Any]:
    """The task-to-morphology network's prediction (``eval --predict``) for task features
    ``task`` (None: the default task): ``morph`` (P, shape (9,), the ensemble's mean),
    ``spread`` (shape (9,), the members' standard deviation), ``members`` and ``model`` (its
    file or bundled name). ``model``: a model file of ``train``/``refit`` (default: bundled)."""
    p, spread, members, name = _core.predict(
        scenario, _vec("task", task), None if model is None else os.fspath(model)
    )
    return {"morph": np.asarray(p), "spread": np.asarray(spread), "members": members, "model": name}


def cli(argv: Sequence[str]) -> None:
    """Runs a ``task2morph`` command line (``["train", "--scenario", "flip-box", ...]``) exactly
    as the program does; its messages go to stderr. Raises Task2MorphError on failure."""
    _core.run_cli([os.fspath(a) for a in argv])


def train(scenario: str, out: PathLike, *, quiet: bool = True, **options: Any) -> Dict[str, str]:
    """Task2Morph's online training (``task2morph train``), with the same options as keyword
    arguments (``tasks=150, seed=1, recipe="paper", max_iter=100, checkpoint=DIR, resume=DIR,
    hidden=[32, 32], ...``). Writes the model file ``out`` and its log beside it, as the CLI
    does; returns their paths (``model``, ``log_csv``, ``log_png``)."""
    cli(["train"] + _flags({"scenario": scenario, "out": out, "quiet": quiet, **options}))
    out = Path(out)
    return {
        "model": str(out),
        "log_csv": str(out.with_suffix(".train.csv")),
        "log_png": str(out.with_suffix(".train.png")),
    }


def refit(scenario: str, from_: Union[PathLike, Sequence[PathLike]], out: PathLike, **options: Any) -> str:
    """Fits an ensemble offline on training logs (``task2morph refit``); returns ``out``."""
    logs = [from_] if isinstance(from_, (str, os.PathLike)) else list(from_)
    cli(["refit", "--scenario", scenario] + [f"--from={os.fspath(p)}" for p in logs]
        + _flags({"out": out, **options}))
    return os.fspath(out)


def experiment(
    which: str,
    *,
    out: PathLike,
    dirs: Optional[Sequence[PathLike]] = None,
    quiet: bool = True,
    **options: Any,
) -> Optional[Dict[str, Any]]:
    """An experiment (``task2morph experiment curves|scatter|paper|merge|mapping``) with the
    same options as keyword arguments (``scenario="flip-box", tasks=20, seed=3, shard="0/2",
    methods=[...], max_iter=..., model=..., resume=True``; ``dirs`` are ``merge``'s shard
    directories). Writes exactly the CLI's files into ``out``; returns the experiment's
    ``summary.json`` as a dict when it wrote one (not for a shard, ``paper`` or ``mapping``)."""
    argv = ["experiment", which] + [os.fspath(d) for d in (dirs or [])]
    flags = {"out": out, **options}
    if which != "merge":
        flags["quiet"] = quiet
    cli(argv + _flags(flags))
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
    """Writes the finger of morphology ``morph`` (9 values) as OBJ meshes plus a URDF into
    ``out_dir`` (``task2morph export``), checked against the scenario's P bounds or
    ``[lower, upper]``; returns the URDF's path. A previous export in ``out_dir`` is refused
    unless ``force``, as by the CLI."""
    return _core.export(_vec("morph", morph), os.fspath(out_dir), scenario, lower, upper, force)
