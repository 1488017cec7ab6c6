"""Experiments on a Ray cluster: the tasks of one ``experiment curves|scatter`` split into
shards, each shard a Ray task running the Python API, the shards merged into exactly the files
the single-machine ``task2morph experiment`` writes (results.json, the CSV, the PNG,
summary.json, summary.md).

    python -m task2morph.ray experiment curves --scenario flip-box --tasks 20 --seed 3 \\
        --shards 4 --out curves [--address ADDR] [--max-iter N ...]

Every option after the driver's own (``--shards``, ``--address``, ``--max-retries``,
``--num-cpus``) goes to the experiment unchanged (``--max-iter``, ``--methods``, ``--model``,
``--schedule``, ...). The whole command line is checked before any task is scheduled.

A seed sweep trains one model per seed as Ray tasks, then evaluates each on the same test
tasks and writes a table with the mean over seeds and its 95% interval:

    python -m task2morph.ray train-sweep --scenario flip-box --seeds 1..5 --tasks 150 \
        --test-tasks 20 --out sweep [--address ADDR] [other train options]

Fault tolerance: a shard whose worker dies is retried (Ray's ``max_retries``) and continues
from the tasks it had finished (the experiment's ``--resume`` in a per-shard scratch
directory on the worker's machine); a finished shard is kept in ``OUT/shards/`` and not run
again when the driver is started again with the same command line.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

from . import Task2MorphError, _core

# The driver's own options; every other option belongs to the experiment.
_RESERVED = ("--shard", "--out", "--resume", "--quiet")


def _import_ray() -> Any:
    """The ``ray`` module, or a Task2MorphError naming the package's ``ray`` extra."""
    try:
        import ray
    except ImportError:
        raise Task2MorphError(
            "Ray is not installed; install the package with its ray extra: pip install './python[ray]'"
        ) from None
    return ray


def shard_dirs(out: Path, shards: int) -> List[Path]:
    """The directory of every shard's results.json under ``out``."""
    return [out / "shards" / f"{i}-of-{shards}" for i in range(shards)]


def _shard_argv(kind: str, argv: Sequence[str], i: int, shards: int, out: Path) -> List[str]:
    """The command line of shard ``i`` writing into ``out``."""
    return ["experiment", kind, *argv, f"--shard={i}/{shards}", f"--out={out}", "--quiet"]


def run_shard(
    kind: str, argv: Sequence[str], i: int, shards: int, scratch_root: Optional[str] = None
) -> str:
    """Runs shard ``i`` of ``shards`` of the experiment on this machine; returns the text of its
    results.json. A scratch directory named after the shard's command line (under
    ``scratch_root``, default the system's temporary directory) lets a retried shard resume
    where the killed one stopped; it holds the worker's process id in ``worker.pid``."""
    key = hashlib.sha256(json.dumps([kind, list(argv), i, shards]).encode()).hexdigest()[:16]
    root = Path(scratch_root or tempfile.gettempdir()) / "task2morph-ray"
    scratch = root / f"{key}-{i}-of-{shards}"
    scratch.mkdir(parents=True, exist_ok=True)
    (scratch / "worker.pid").write_text(str(os.getpid()))
    _core.run_cli(_shard_argv(kind, argv, i, shards, scratch) + ["--resume"])
    return (scratch / "results.json").read_text()


def _finished(path: Path, kind: str, i: int, shards: int) -> bool:
    """Whether ``path`` holds the finished results of shard ``i`` of this experiment."""
    try:
        r = json.loads(path.read_text())
    except (OSError, ValueError):
        return False
    return r.get("kind") == kind and r.get("shard") == [i, shards]


def _write(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` atomically (a temporary sibling renamed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def experiment(
    kind: str,
    argv: Sequence[str],
    shards: int,
    out: Path,
    address: Optional[str] = None,
    max_retries: int = 3,
    num_cpus: Optional[int] = None,
    scratch: Optional[Path] = None,
) -> Optional[dict]:
    """Runs ``experiment KIND ARGV`` as ``shards`` Ray tasks and merges them into ``out``;
    returns the merged summary.json. Raises Task2MorphError for a bad command line before
    anything is scheduled. ``scratch``: the workers' scratch root (default: their temporary
    directory)."""
    if kind not in ("curves", "scatter"):
        raise Task2MorphError(f"unknown experiment {kind!r} (Ray runs curves or scatter)")
    if shards < 1:
        raise Task2MorphError(f"--shards must be at least 1, got {shards}")
    bad = [a for a in argv if a.split("=", 1)[0] in _RESERVED]
    if bad:
        raise Task2MorphError(f"{bad[0]} is set by the Ray driver (see --help)")
    # The whole command line, checked before any task is scheduled (shard 0 stands for all).
    spec = json.loads(_core.experiment_check([kind, *argv, f"--shard=0/{shards}", f"--out={out}"]))
    if shards > spec["tasks"]:
        raise Task2MorphError(f"--shards {shards} is more than the experiment's {spec['tasks']} tasks")
    dirs = shard_dirs(out, shards)
    todo = [i for i in range(shards) if not _finished(dirs[i] / "results.json", kind, i, shards)]

    ray = _import_ray()  # only the driver and its workers need Ray

    if todo:
        if not ray.is_initialized():
            ray.init(address=address, num_cpus=num_cpus if address is None else None)
        task = ray.remote(run_shard).options(max_retries=max_retries, retry_exceptions=False)
        root = None if scratch is None else str(scratch)
        pending = {task.remote(kind, list(argv), i, shards, root): i for i in todo}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            i = pending.pop(done[0])
            # A finished shard goes to disk at once: a restarted driver does not run it again.
            _write(dirs[i] / "results.json", ray.get(done[0]))
            print(f"shard {i + 1} of {shards} done", file=sys.stderr)
    # The driver owns `out`: a restarted driver merges the same shards into it again.
    _core.run_cli(["experiment", "merge", *map(str, dirs), f"--out={out}", "--force"])
    summary = out / "summary.json"
    return json.loads(summary.read_text()) if summary.exists() else None


def parse_seeds(text: str) -> List[int]:
    """``1..5`` (inclusive) or ``1,3,7``: the seeds of a sweep."""
    try:
        if ".." in text:
            a, b = text.split("..", 1)
            seeds = list(range(int(a), int(b) + 1))
        else:
            seeds = [int(x) for x in text.split(",")]
    except ValueError:
        raise Task2MorphError(f"--seeds {text!r}: expected A..B or a comma-separated list") from None
    if not seeds or len(set(seeds)) != len(seeds):
        raise Task2MorphError(f"--seeds {text!r}: no seeds, or a seed twice")
    return seeds


def train_model(argv: Sequence[str], seed: int) -> Dict[str, bytes]:
    """Trains one model (``train ARGV --seed SEED``) on this machine; returns its files' bytes
    (the model and its log, by suffix: ``.json``, ``.train.csv``, ``.train.png``)."""
    with tempfile.TemporaryDirectory(prefix="task2morph-ray-") as d:
        out = Path(d) / "model.json"
        _core.run_cli(["train", *argv, f"--seed={seed}", f"--out={out}", "--quiet"])
        return {
            ".json": out.read_bytes(),
            ".train.csv": out.with_suffix(".train.csv").read_bytes(),
            ".train.png": out.with_suffix(".train.png").read_bytes(),
        }


# two-sided 95% Student t quantiles by degrees of freedom (1..30); 1.96 beyond.
_T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def mean_interval(values: Sequence[float]) -> Tuple[float, float, float]:
    """The mean of ``values`` and its 95% Student t interval (the mean twice for one value)."""
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, m, m
    sd = (sum((v - m) ** 2 for v in values) / (n - 1)) ** 0.5
    h = (_T95[n - 2] if n - 1 <= len(_T95) else 1.96) * sd / n ** 0.5
    return m, m - h, m + h


def train_sweep(
    scenario: str,
    seeds: Sequence[int],
    train_argv: Sequence[str],
    test_tasks: int,
    out: Path,
    test_seed: int = 3,
    max_iter: Optional[int] = None,
    address: Optional[str] = None,
    max_retries: int = 3,
    num_cpus: Optional[int] = None,
) -> Dict[str, Any]:
    """Trains one model per seed (``train --scenario S ARGV --seed K``) as Ray tasks, evaluates
    every model on the same test tasks (``experiment curves --methods task2morph-f
    --model``, the test stream of ``test_seed``) and writes ``out/seed-K/`` (the model, its
    log, its experiment's files) and ``out/sweep.csv``/``out/sweep.md``: each seed's mean and
    median final loss, then their mean over seeds with a 95% t interval. Returns the table.
    Every argument is checked before anything is scheduled."""
    bad = [a for a in train_argv if a.split("=", 1)[0] in ("--seed", "--out", "--resume",
                                                           "--checkpoint", "--quiet")]
    if bad:
        raise Task2MorphError(f"{bad[0]} is set by the sweep (see --help)")
    it = [] if max_iter is None else [f"--max-iter={max_iter}"]
    train_argv = [f"--scenario={scenario}", *train_argv, *it]
    out.mkdir(parents=True, exist_ok=True)
    for k in seeds:
        _core.train_check([*train_argv, f"--seed={k}", f"--out={out / f'seed-{k}' / 'model.json'}"])
    eval_argv = [f"--scenario={scenario}", f"--tasks={test_tasks}", f"--seed={test_seed}",
                 "--methods=task2morph-f", *it]
    _core.experiment_check(["curves", *eval_argv, f"--out={out}"])

    ray = _import_ray()

    if not ray.is_initialized():
        ray.init(address=address, num_cpus=num_cpus if address is None else None)
    trainer = ray.remote(train_model).options(max_retries=max_retries, retry_exceptions=False)
    models = {}
    pending = {}
    for k in seeds:
        model = out / f"seed-{k}" / "model.json"
        if model.exists():  # trained by an earlier run of the driver
            models[k] = model
        else:
            pending[trainer.remote(train_argv, k)] = k
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        k = pending.pop(done[0])
        files = ray.get(done[0])
        model = out / f"seed-{k}" / "model.json"
        for suffix in (".train.csv", ".train.png", ".json"):  # the model last: it marks done
            path = model.with_suffix(suffix)
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_bytes(files[suffix])
            os.replace(tmp, path)
        models[k] = model
        print(f"seed {k}: trained", file=sys.stderr)
    # Every model on the same test tasks; the model travels as text to the workers.
    evaluator = ray.remote(_evaluate).options(max_retries=max_retries, retry_exceptions=False)
    refs = {evaluator.remote(eval_argv, models[k].read_text()): k for k in seeds}
    rows = []
    while refs:
        done, _ = ray.wait(list(refs), num_returns=1)
        k = refs.pop(done[0])
        d = out / f"seed-{k}"
        _write(d / "eval-shard" / "results.json", ray.get(done[0]))
        _core.run_cli(
            ["experiment", "merge", str(d / "eval-shard"), f"--out={d / 'eval'}", "--force"]
        )
        s = json.loads((d / "eval" / "summary.json").read_text())
        f = s["methods"]["task2morph-f"]
        rows.append((k, f["mean_final_loss"], f["median_final_loss"]))
    rows.sort()
    mean, lo, hi = mean_interval([r[1] for r in rows])
    csv = "seed,mean_final_loss,median_final_loss\n" + "".join(f"{k},{m!r},{md!r}\n" for k, m, md in rows)
    _write(out / "sweep.csv", csv)
    md = (
        f"# {scenario}: one model per seed, task2morph-f on {test_tasks} test tasks of seed {test_seed}\n\n"
        "| seed | mean final loss | median final loss |\n|---|---|---|\n"
        + "".join(f"| {k} | {m:.4f} | {md_:.4f} |\n" for k, m, md_ in rows)
        + f"\nmean over {len(rows)} seeds: {mean:.4f} [95% t interval {lo:.4f}, {hi:.4f}]\n"
    )
    _write(out / "sweep.md", md)
    print(md, file=sys.stderr)
    return {"seeds": [r[0] for r in rows], "mean_final_loss": [r[1] for r in rows],
            "median_final_loss": [r[2] for r in rows], "mean": mean, "interval": (lo, hi)}


def _evaluate(eval_argv: Sequence[str], model_text: str) -> str:
    """The evaluation experiment of one model (given as its file's text) on this machine;
    returns its results.json text."""
    with tempfile.TemporaryDirectory(prefix="task2morph-ray-") as d:
        model = Path(d) / "model.json"
        model.write_text(model_text)
        _core.run_cli(["experiment", "curves", *eval_argv, f"--model={model}", f"--out={d}", "--quiet"])
        return (Path(d) / "results.json").read_text()


def main(args: Optional[Sequence[str]] = None) -> int:
    """``python -m task2morph.ray``: parses the command line and runs it; returns the exit
    code (1 with the CLI's one-line message on an error)."""
    p = argparse.ArgumentParser(
        prog="python -m task2morph.ray",
        description="task2morph experiments as Ray tasks, merged into the single-machine files.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    e = sub.add_parser(
        "experiment",
        help="curves or scatter, sharded over Ray; other options go to the experiment",
    )
    e.add_argument("kind", choices=["curves", "scatter"])
    e.add_argument("--shards", type=int, required=True, help="number of Ray tasks")
    e.add_argument("--out", type=Path, required=True, help="output directory")
    e.add_argument("--address", help="a running Ray cluster (default: a local one)")
    e.add_argument("--max-retries", type=int, default=3, help="retries of a shard whose worker died")
    e.add_argument("--num-cpus", type=int, help="CPUs of the local Ray instance")
    e.add_argument("--scratch", type=Path, help="the workers' scratch root (default: their temp dir)")
    t = sub.add_parser(
        "train-sweep",
        help="one model per seed, each evaluated on the same test tasks; other options go to train",
    )
    t.add_argument("--scenario", required=True)
    t.add_argument("--seeds", required=True, help="A..B (inclusive) or a comma-separated list")
    t.add_argument("--test-tasks", type=int, default=20, help="test tasks of the evaluation")
    t.add_argument("--test-seed", type=int, default=3, help="seed of the test-task stream")
    t.add_argument("--max-iter", type=int, help="L-BFGS-B cap of training and evaluation runs")
    t.add_argument("--out", type=Path, required=True, help="output directory")
    t.add_argument("--address", help="a running Ray cluster (default: a local one)")
    t.add_argument("--max-retries", type=int, default=3)
    t.add_argument("--num-cpus", type=int, help="CPUs of the local Ray instance")
    ns, rest = p.parse_known_args(args)
    try:
        _import_ray()  # before any work: the driver cannot run without Ray
        if ns.command == "train-sweep":
            train_sweep(ns.scenario, parse_seeds(ns.seeds), rest, ns.test_tasks, ns.out,
                        ns.test_seed, ns.max_iter, ns.address, ns.max_retries, ns.num_cpus)
        else:
            experiment(
                ns.kind, rest, ns.shards, ns.out, ns.address, ns.max_retries, ns.num_cpus,
                ns.scratch
            )
    except Task2MorphError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Run the importable module's main, so that Ray pickles run_shard by reference.
    from task2morph.ray import main as _main

    sys.exit(_main())
