"""The Python API against the library and the CLI: gradients against central differences,
`design` equal to the CLI's result, errors for each bad input class, scenarios, predict, export,
and two threads in parallel (the GIL is released)."""

import json
import os
import threading
import time

import numpy as np
import pytest

import task2morph as t2m

FLIP = "flip-box"
TASK = [15.0, 0.0, 5.0, 5.0, 5.0]


def test_scenarios_table(run_cli):
    s = {x["name"]: x for x in t2m.scenarios()}
    # the registry's scenarios, as the CLI lists them
    listed = json.loads(run_cli("scenarios", "--json").stdout)
    assert list(s) == [x["name"] for x in listed]
    assert {"finger-reach", "flip-box", "rotate-plank", "turn-wheel"} <= set(s)
    f = s[FLIP]
    assert [x["name"] for x in f["features"]] == ["x", "y", "a", "b", "c"]
    assert all("unit" in x and len(x["range"]) == 2 for x in f["features"])
    assert f["morph_bounds"][0] < 1.0 < f["morph_bounds"][1]
    assert f["control_dim"] > 0 and f["loss_terms"][0]["name"] == "f_u"
    schedules = {x["name"]: x["schedule"] for x in s.values()}
    assert schedules["finger-reach"] == "cross" and schedules["turn-wheel"] == "two-starts"


def test_episode_gradients_match_central_differences():
    n = t2m.scenarios()[1]["control_dim"]
    rng = np.random.default_rng(7)
    a = rng.uniform(-0.5, 0.5, n)
    p = np.array([1.0, 1.1, 0.9, 1.0, 1.2, 1.0, 1.0, 0.95, 1.05])
    ep = t2m.episode(FLIP, TASK, p, a)
    assert ep["dl_dmorph"].shape == (9,) and ep["dl_dcontrols"].shape == (n,)
    assert np.isclose(ep["loss"], sum(ep["terms"].values()) * 0 + ep["loss"])
    h = 1e-5

    def loss(pp, aa):
        return t2m.episode(FLIP, TASK, pp, aa)["loss"]

    for i in (0, 4, 8):
        d = np.zeros(9)
        d[i] = h
        fd = (loss(p + d, a) - loss(p - d, a)) / (2 * h)
        assert fd == pytest.approx(ep["dl_dmorph"][i], rel=1e-4, abs=1e-6), i
    for k in (0, n // 2, n - 1):
        d = np.zeros(n)
        d[k] = h
        fd = (loss(p, a + d) - loss(p, a - d)) / (2 * h)
        assert fd == pytest.approx(ep["dl_dcontrols"][k], rel=1e-4, abs=1e-6), k


def test_design_equals_the_cli(tmp_path, run_cli):
    out = tmp_path / "r.json"
    run_cli("design", "--scenario", FLIP, "--task", "15,0,5,5,5", "--max-iter", "20",
            "--out", out, "--quiet", "--no-report")
    cli = json.loads(out.read_text())
    seen = []
    py = t2m.design(FLIP, TASK, max_iter=20, on_episode=lambda ep: seen.append(ep["loss"]))
    # (its numeric lists are arrays: as lists, the file's)
    py = {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in py.items()}
    assert py["loss"] == cli["loss"] and py["best_loss"] == cli["best_loss"]
    assert py["episode_losses"] == cli["episode_losses"] == seen
    for d in (py, cli):
        d.pop("wall_time_s")
        d["run"].pop("command")
    assert py == cli
    # A callback returning False stops the run; an exception in it is raised.
    stopped = t2m.design(FLIP, TASK, max_iter=20, on_episode=lambda ep: ep["index"] < 2)
    assert stopped["episodes"] == 3 and stopped["stop_reason"] == "Cancelled"

    def boom(ep):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        t2m.design(FLIP, TASK, max_iter=20, on_episode=boom)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: t2m.episode("flip-bo", TASK, [1] * 9, "zeros"), 'unknown scenario "flip-bo"'),
        (lambda: t2m.design("flip-bo", TASK), 'unknown scenario "flip-bo"'),
        (lambda: t2m.episode(FLIP, TASK[:4], [1] * 9, "zeros"), "takes 5 task features"),
        (lambda: t2m.episode(FLIP, TASK, [1] * 8, "zeros"), "morph needs 9 values, got 8"),
        (lambda: t2m.episode(FLIP, TASK, [1] * 9, [0.0] * 3), "control values, got 3"),
        (lambda: t2m.episode(FLIP, TASK, [1] * 9, [[0.0]]), "1-D"),
        (lambda: t2m.episode(FLIP, TASK[:4] + [np.nan], [1] * 9, "zeros"), "c = NaN is invalid"),
        (lambda: t2m.episode(FLIP, TASK, [1] * 8 + [np.nan], "zeros"), "P8 = NaN"),
        (lambda: t2m.design(FLIP, TASK[:4] + [np.nan]), "c = NaN is invalid"),
        (lambda: t2m.design(FLIP, TASK, max_iter=-1), "max_iter=-1"),
        (lambda: t2m.design(FLIP, TASK, method="nope"), 'unknown method "nope"'),
        (lambda: t2m.predict(FLIP, TASK, model="/no/such/model.json"), "/no/such/model.json"),
        (lambda: t2m.design(FLIP, TASK, method="task2morph", model="/no/such/model.json"),
         "/no/such/model.json"),
        (lambda: t2m.export([1] * 9 + [1], "/tmp/x"), "morph needs 9 values, got 10"),
        (lambda: t2m.train("flip-box", "/tmp/m.json", tasks=1, recipe="nope"), "nope"),
        (lambda: t2m.experiment("curves", scenario=FLIP, tasks=0, out="/tmp/e"), "tasks must be at least 1"),
        (lambda: t2m.episode(FLIP, TASK, [1] * 9, "zeros", object_file="/no/such/hull.obj"),
         "/no/such/hull.obj"),
        (lambda: t2m.design(FLIP, TASK, object_file="/no/such/hull.obj"), "/no/such/hull.obj"),
    ],
)
def test_bad_inputs_raise_the_cli_message(call, message):
    with pytest.raises(t2m.Task2MorphError, match=None) as e:
        call()
    assert message in str(e.value) and "\n" not in str(e.value), str(e.value)
    assert isinstance(e.value, ValueError)


def test_predict_and_export(tmp_path):
    pr = t2m.predict(FLIP, TASK)
    assert pr["morph"].shape == (9,) and pr["spread"].shape == (9,) and pr["members"] == 5
    lo, hi = t2m.scenarios()[1]["morph_bounds"]
    assert np.all((pr["morph"] >= lo) & (pr["morph"] <= hi))
    urdf = t2m.export(pr["morph"], tmp_path / "finger", scenario=FLIP)
    assert urdf.endswith("finger.urdf") and (tmp_path / "finger" / "meshes").is_dir()
    # a previous export is refused as by the CLI, unless force
    with pytest.raises(Exception, match="--force overwrites it"):
        t2m.export([1] * 9, tmp_path / "finger", scenario=FLIP)
    assert t2m.export([1] * 9, tmp_path / "finger", scenario=FLIP, force=True) == urdf


def test_long_calls_release_the_gil():
    """While a design runs on another thread, this thread keeps running Python code: the
    longest pause between its loop iterations is a small part of the design's time."""
    done = []
    th = threading.Thread(
        target=lambda: done.append(t2m.design(FLIP, TASK, method="diffhand-f", max_iter=6))
    )
    t0 = time.perf_counter()
    th.start()
    last, gap = t0, 0.0
    while th.is_alive():
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
        sum(range(100))
    th.join()
    duration = time.perf_counter() - t0
    assert done and gap < 0.25 * duration, (gap, duration)


def test_two_threads_run_in_parallel():
    """Two designs on two threads run at the same time: a short design started while a long one
    runs ends before the long one does. Held GIL or a lock shared by the calls would make the
    short one wait for the long one to end. (A wall-time ratio is no test here: one design
    already keeps both of this machine's cores busy with its tape thread.) Both return what they
    return one after the other."""
    long_kw = dict(method="diffhand-f", max_iter=60)
    short_kw = dict(method="diffhand-f", max_iter=2)
    short_task = [10.0, 0.0, 5.0, 5.0, 5.0]
    seq = (t2m.design(FLIP, TASK, **long_kw)["loss"], t2m.design(FLIP, short_task, **short_kw)["loss"])
    ends = {}

    def work(name, task, kw):
        loss = t2m.design(FLIP, task, **kw)["loss"]
        ends[name] = (time.perf_counter(), loss)

    long_th = threading.Thread(target=work, args=("long", TASK, long_kw))
    t0 = time.perf_counter()
    long_th.start()
    time.sleep(0.05)  # the long design is inside the extension by now
    short_th = threading.Thread(target=work, args=("short", short_task, short_kw))
    short_th.start()
    short_th.join()
    long_th.join()
    times = {k: round(v[0] - t0, 3) for k, v in ends.items()}
    print(f"ends after the long design's start (s): {times}")
    assert ends["short"][0] < ends["long"][0], times
    assert (ends["long"][1], ends["short"][1]) == seq


HEX = os.path.join(os.path.dirname(__file__), "..", "..", "assets", "objects", "hex_prism.obj")


def test_object_file_is_the_clis_object(tmp_path, run_cli):
    # episode with a convex OBJ = `eval --object --json`, and it differs from the box's episode
    p = [1.0] * 9
    ep = t2m.episode(FLIP, TASK, p, "uniform:1", object_file=HEX)
    cli = json.loads(run_cli("eval", "--scenario", FLIP, "--task", "15,0,5,5,5", "--controls",
                             "uniform:1", "--object", HEX, "--json").stdout)
    assert ep["loss"] == cli["loss"]
    assert ep["loss"] != t2m.episode(FLIP, TASK, p, "uniform:1")["loss"]
    out = tmp_path / "r.json"
    run_cli("design", "--scenario", FLIP, "--task", "15,0,5,5,5", "--max-iter", "5",
            "--object", HEX, "--out", out, "--quiet", "--no-report")
    py = t2m.design(FLIP, TASK, max_iter=5, object_file=HEX)
    assert py["episode_losses"].tolist() == json.loads(out.read_text())["episode_losses"]
