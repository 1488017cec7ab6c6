"""Experiments on a Ray cluster: the tasks of one ``experiment curves|scatter`` split into
shards, each shard a Ray task running the Python API, the shards merged into exactly the files
the single-machine ``task2morph experiment`` writes (results.json, the CSV, the PNG,
summary.json, summary.md).

    python -m task2morph.ray experiment curves --scenario flip-box --tasks 20 --seed 3 \\
        --shards 4 --out curves [--address ADDR] [--max-iter N ...]

Every option after the driver's own (``--shards``, ``--address``, ``--max-retries``,
``--num-cpus``) goes to the experiment unchanged (``--max-iter``, ``--methods``, ``--model``,
``--schedule``, ...). The whole command line is checked before any task is scheduled.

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
from typing import List, Optional, Sequence

from . import Task2MorphError, _core

# The driver's own options; every other option belongs to the experiment.
_RESERVED = ("--shard", "--out", "--resume", "--quiet")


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

    import ray  # only the driver and its workers need Ray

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
    _core.run_cli(["experiment", "merge", *map(str, dirs), f"--out={out}"])
    summary = out / "summary.json"
    return json.loads(summary.read_text()) if summary.exists() else None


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
    ns, rest = p.parse_known_args(args)
    try:
        experiment(
            ns.kind, rest, ns.shards, ns.out, ns.address, ns.max_retries, ns.num_cpus, ns.scratch
        )
    except Task2MorphError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Run the importable module's main, so that Ray pickles run_shard by reference.
    from task2morph.ray import main as _main

    sys.exit(_main())
