"""The Ray driver on a local Ray instance (`ray.init(num_cpus=2)`, no network): a sharded
experiment merges into exactly the single-process experiment's files, a worker killed mid-shard
is retried and resumes without changing the result, and a bad argument fails before any task is
scheduled."""

import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

import task2morph as t2m

ray = pytest.importorskip("ray")
from task2morph import ray as t2m_ray  # noqa: E402

ARGV = ["--scenario", "flip-box", "--tasks", "6", "--seed", "2", "--max-iter", "4"]


def _strip(doc):
    """A results.json or summary.json without its wall times (which no two runs share)."""
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items() if "wall_time" not in k}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def _same_experiment(a: Path, b: Path):
    for name in ("results.json", "summary.json"):
        assert _strip(json.loads((a / name).read_text())) == _strip(
            json.loads((b / name).read_text())
        ), name
    for name in ("scatter.csv", "scatter.png"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert (b / "summary.md").is_file()


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    """The single-process experiment (the module's `experiment`, i.e. the CLI's code)."""
    out = tmp_path_factory.mktemp("single")
    t2m.experiment("scatter", out=out, scenario="flip-box", tasks=6, seed=2, max_iter=4)
    return out


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_bad_arguments_fail_before_scheduling(tmp_path):
    assert not ray.is_initialized()
    bad = [
        (["--scenario", "flip-bo", "--tasks", "6"], 2, 'unknown scenario "flip-bo"'),
        (["--scenario", "flip-box", "--tasks", "0"], 2, "--tasks must be at least 1"),
        (["--scenario", "flip-box", "--tasks", "6", "--max-iter", "x"], 2, "--max-iter"),
        (["--scenario", "flip-box", "--tasks", "6", "--model", "/no/model.json"], 2, "/no/model.json"),
        (["--scenario", "flip-box", "--tasks", "6", "--shard", "0/2"], 2, "--shard is set by the Ray driver"),
        (ARGV, 0, "--shards must be at least 1"),
        (ARGV, 7, "more than the experiment's 6 tasks"),
    ]
    for argv, shards, message in bad:
        with pytest.raises(t2m.Task2MorphError) as e:
            t2m_ray.experiment("scatter", argv, shards, tmp_path / "out")
        assert message in str(e.value), str(e.value)
    assert not ray.is_initialized(), "a bad argument must fail before Ray starts"
    assert t2m_ray.main(["experiment", "scatter", "--shards", "2", "--out", str(tmp_path),
                         "--scenario", "nope"]) == 1


def test_sharded_equals_single_process(single, local_ray, tmp_path):
    out = tmp_path / "sharded"
    summary = t2m_ray.experiment("scatter", ARGV, 3, out, scratch=tmp_path / "scratch")
    assert summary["tasks"] == 6
    _same_experiment(single, out)
    # Started again: the finished shards on disk are not run again.
    t0 = time.perf_counter()
    t2m_ray.experiment("scatter", ARGV, 3, out, scratch=tmp_path / "scratch2")
    assert not (tmp_path / "scratch2").exists() and time.perf_counter() - t0 < 5
    _same_experiment(single, out)


def test_a_killed_worker_is_retried(single, local_ray, tmp_path):
    scratch = tmp_path / "scratch"
    killed = []

    def killer():
        # Kill shard 0's worker once it has finished a task (its partial results exist).
        deadline = time.time() + 120
        while time.time() < deadline and not killed:
            for d in scratch.glob("task2morph-ray/*-0-of-2"):
                if (d / "results.partial.json").exists() and (d / "worker.pid").exists():
                    pid = int((d / "worker.pid").read_text())
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
            time.sleep(0.05)

    th = threading.Thread(target=killer)
    th.start()
    out = tmp_path / "out"
    t2m_ray.experiment("scatter", ARGV, 2, out, scratch=scratch)
    th.join()
    assert killed, "the shard finished before its worker could be killed"
    (d,) = scratch.glob("task2morph-ray/*-0-of-2")
    assert int((d / "worker.pid").read_text()) != killed[0], "the shard was not retried"
    _same_experiment(single, out)


def test_train_sweep(local_ray, tmp_path):
    """Two seeds, two training tasks each, evaluated on the same two test tasks; each seed's
    model equals the model `train` makes with that seed, and the table has both."""
    with pytest.raises(t2m.Task2MorphError, match="unknown recipe|nope"):
        t2m_ray.train_sweep("flip-box", [1, 2], ["--tasks=2", "--recipe=nope"], 2, tmp_path / "bad")
    with pytest.raises(t2m.Task2MorphError, match="--seeds"):
        t2m_ray.parse_seeds("1..x")
    out = tmp_path / "sweep"
    table = t2m_ray.train_sweep("flip-box", t2m_ray.parse_seeds("1..2"), ["--tasks=2"], 2, out,
                                max_iter=3)
    assert table["seeds"] == [1, 2] and table["interval"][0] <= table["mean"] <= table["interval"][1]
    assert (out / "sweep.md").is_file() and len((out / "sweep.csv").read_text().splitlines()) == 3
    local = tmp_path / "local.json"
    t2m.train("flip-box", local, tasks=2, seed=2, max_iter=3)
    a, b = json.loads(local.read_text()), json.loads((out / "seed-2" / "model.json").read_text())
    a.pop("provenance", None), b.pop("provenance", None)
    assert a == b
    assert (out / "seed-1" / "eval" / "curves.csv").is_file()
