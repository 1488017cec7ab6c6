"""The API a numpy user expects (issue 33, section 5): arrays out, errors in the words of the
keyword arguments, signatures and numpydoc docstrings that say what a call takes, a batch
``predict``, the design check's warnings from ``episode``, ``cli`` with a string, and the Ray
driver without Ray."""

import inspect
import json
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

import task2morph as t2m
from conftest import REPO

FLIP = "flip-box"
TASK = [15.0, 0.0, 5.0, 5.0, 5.0]


def test_design_returns_arrays(run_cli):
    r = t2m.design(FLIP, TASK, max_iter=2)
    n = {s["name"]: s for s in t2m.scenarios()}[FLIP]["control_dim"]
    for key, shape in [("best_morph", (9,)), ("morph", (9,)), ("init_morph", (9,)),
                       ("best_controls", (n,)), ("controls", (n,)), ("task", (5,)),
                       ("episode_losses", (r["episodes"],))]:
        assert isinstance(r[key], np.ndarray) and r[key].shape == shape, key


@pytest.mark.parametrize(
    "call, says, never",
    [
        (lambda: t2m.design(FLIP, TASK, max_iter=-1), "max_iter=-1 is invalid", "--"),
        (lambda: t2m.design(FLIP, TASK, max_iter=0), "max_iter must be at least 1", "max_evals"),
        (lambda: t2m.design(FLIP, TASK, method="task2morph", from_result="/no/r.json"),
         "from_result", "--from"),
        (lambda: t2m.experiment("curves", scenario=FLIP, tasks=0, out="/tmp/e"),
         "tasks must be at least 1", "--"),
    ],
)
def test_errors_speak_of_keyword_arguments(call, says, never):
    with pytest.raises(t2m.Task2MorphError) as e:
        call()
    assert says in str(e.value) and never not in str(e.value), str(e.value)


def test_refit_over_a_model_names_force_true(tmp_path):
    # (the output is checked before the logs are read)
    log = tmp_path / "m.train.csv"
    out = tmp_path / "refit.json"
    out.write_text("{}")
    with pytest.raises(t2m.Task2MorphError) as e:
        t2m.refit(FLIP, log, out, members=1)
    assert "force=True overwrites it" in str(e.value) and "--" not in str(e.value), str(e.value)


def test_a_misspelt_keyword_is_a_type_error():
    with pytest.raises(TypeError, match=r"experiment\(\) got an unexpected keyword argument 'max_iters'.*'max_iter'"):
        t2m.experiment("curves", scenario=FLIP, max_iters=3, out="/tmp/e")
    with pytest.raises(TypeError, match="'taskz'"):
        t2m.train(FLIP, "/tmp/m.json", taskz=1)


def test_signatures_say_what_is_required():
    design = inspect.signature(t2m.design).parameters
    assert design["scenario"].default is inspect.Parameter.empty
    with pytest.raises(TypeError):
        t2m.design()  # type: ignore[call-arg]


def test_docstrings_have_parameters_and_returns_and_the_module_lists_the_functions():
    functions = [n for n in t2m.__all__ if inspect.isfunction(getattr(t2m, n))]
    for name in functions:
        doc = inspect.getdoc(getattr(t2m, name))
        params = inspect.signature(getattr(t2m, name)).parameters
        if params:
            assert "Parameters\n----------" in doc, name
            for p in params:
                assert re.search(rf"^(\*\*)?(\w+, )*{p}\b", doc, re.M), (name, p)
        assert "Returns\n-------" in doc, name
        assert re.search(rf"^{name}\n    ", t2m.__doc__, re.M), f"the module docstring lists {name}"
    # design's docstring names every method the command line knows
    with pytest.raises(t2m.Task2MorphError) as e:
        t2m.design(FLIP, TASK, method="nope")
    known = re.search(r"\(known: ([^)]*)\)", str(e.value))
    assert known, str(e.value)
    for m in re.split(r",\s*", known[1]):
        assert f'"{m}"' in t2m.design.__doc__, m


def test_predict_takes_a_batch():
    tasks = np.array([TASK, [10.0, 1.0, 4.0, 6.0, 5.0]])
    batch = t2m.predict(FLIP, tasks)
    assert batch["morph"].shape == (2, 9) and batch["spread"].shape == (2, 9)
    for i, task in enumerate(tasks):
        one = t2m.predict(FLIP, task)
        assert np.array_equal(batch["morph"][i], one["morph"])
        assert np.array_equal(batch["spread"][i], one["spread"])


def test_episode_returns_the_design_checks_warnings_and_warns_on_extrapolation(run_cli):
    # the box's hinge far left of the finger's reach: the CLI's warnings, the same list
    task, p = "30,0,5,5,5", [1.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]
    cli = json.loads(run_cli("eval", "--scenario", FLIP, "--task", task, "--morph",
                             ",".join(map(str, p)), "--json").stdout)
    with pytest.warns(t2m.ExtrapolationWarning, match="x = 30 lies outside"):
        ep = t2m.episode(FLIP, [float(x) for x in task.split(",")], p, "zeros")
    assert ep["warnings"] == cli["warnings"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a task inside the ranges does not warn
        assert isinstance(t2m.episode(FLIP, TASK, [1.0] * 9, "zeros")["warnings"], list)


def test_cli_splits_a_string(capfd):
    t2m.cli("scenarios --json")
    listed = json.loads(capfd.readouterr().out)
    assert [s["name"] for s in listed] == [s["name"] for s in t2m.scenarios()]


def test_the_ray_driver_without_ray_names_the_extra():
    # `import ray` fails as it does where Ray is not installed
    code = ("import sys; sys.modules['ray'] = None; from task2morph.ray import main; "
            "sys.exit(main(['experiment', 'scatter', '--scenario', 'flip-box', '--tasks', '2', "
            "'--shards', '2', '--out', 'never-written']))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO / "target")
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install './python[ray]'" in lines[0], p.stderr
    assert "pip install './python[ray]'" in (REPO / "README.md").read_text()
