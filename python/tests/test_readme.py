"""The README's Python section, run as a person types it: the one-line design prints the CLI's
loss, the Ray line writes the experiment's files, and its install line is the one
python/ci.sh runs."""

import json
import shlex
import subprocess
import sys

import pytest

from conftest import REPO


def _commands():
    """The command lines of the README's `## Python` section (its sh blocks)."""
    text = (REPO / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    lines, inside = [], False
    for line in section.splitlines():
        if line.startswith("```"):
            inside = line == "```sh"
            continue
        if inside and line.strip():
            lines.append(line.strip())
    return lines


def test_the_readme_lines_are_the_tested_ones():
    cmds = _commands()
    assert cmds[0] == "pip install ./python"
    assert "./python\n" in (REPO / "python" / "ci.sh").read_text()  # ci.sh runs it
    assert any(c.startswith("python -c ") for c in cmds)
    assert sum(c.startswith("python -m task2morph.ray ") for c in cmds) == 2


def test_readme_design_line_prints_the_cli_loss(tmp_path, run_cli):
    (line,) = [c for c in _commands() if c.startswith("python -c ")]
    argv = shlex.split(line)
    out = subprocess.run([sys.executable] + argv[1:], capture_output=True, text=True, check=True)
    r = tmp_path / "r.json"
    run_cli("design", "--scenario", "flip-box", "--task", "15,0,5,5,5", "--max-iter", "20",
            "--out", r, "--quiet", "--no-report")
    assert float(out.stdout) == json.loads(r.read_text())["loss"]


def test_readme_ray_lines(tmp_path):
    pytest.importorskip("ray")
    lines = [c for c in _commands() if c.startswith("python -m task2morph.ray ")]
    assert len(lines) == 2
    for line in lines:
        argv = shlex.split(line)
        subprocess.run([sys.executable] + argv[1:], cwd=tmp_path, check=True,
                       capture_output=True, text=True)
    for name in ("results.json", "scatter.csv", "scatter.png", "summary.json", "summary.md"):
        assert (tmp_path / "ray-scatter" / name).is_file(), name
    assert (tmp_path / "sweep" / "sweep.md").is_file()
