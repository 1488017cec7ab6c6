"""The recordings the CLI writes, checked with Rerun's own tool (`rerun rrd verify`, `rerun rrd
stats`) of pip's rerun-sdk at the Rust SDK's version (python/ci.sh installs it; issue 35 §1):
a `design --save` run, and a whole studio session (`studio --demo --record`) under Xvfb ended by
Ctrl-C, as a person would end it. Skipped without the `rerun` tool, without the cargo-built
CLI, or (the session) without Xvfb."""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import cli_command


def _rerun():
    """The `rerun` CLI of this venv's rerun-sdk (or on PATH), else skip."""
    here = Path(sys.executable).parent / "rerun"
    tool = str(here) if here.is_file() else shutil.which("rerun")
    if tool is None:
        pytest.skip("rerun-sdk is not installed (python/ci.sh installs it)")
    return tool


def _cli():
    """The cargo-built task2morph (the one with the studio and the recorder), else skip."""
    cmd = cli_command()
    if len(cmd) != 1:
        pytest.skip("needs the cargo-built task2morph (cargo test builds it)")
    return cmd[0]


def _stats(tool, rrd):
    """`rerun rrd verify` and `rerun rrd stats` of `rrd`: both succeed; the stats' text."""
    verify = subprocess.run([tool, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    stats = subprocess.run([tool, "rrd", "stats", str(rrd)], capture_output=True, text=True)
    assert stats.returncode == 0, stats.stderr
    return stats.stdout


def test_a_design_recording_passes_rerun_rrd_stats(tmp_path):
    tool, cli = _rerun(), _cli()
    rrd = tmp_path / "run.rrd"
    argv = ["design", "--scenario", "flip-box", "--max-iter", "2", "--out", "r.json", "--save", str(rrd)]
    p = subprocess.run([cli] + argv, capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    stats = _stats(tool, rrd)
    for entity in ("/loss/total", "/morph/p/joint_1_width", "/world/scene/contacts"):
        assert entity in stats, entity
    assert "episode:" in stats and "sim_time:" in stats


def test_a_studio_session_ended_by_ctrl_c_passes_rerun_rrd_stats(tmp_path):
    tool, cli = _rerun(), _cli()
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("the studio needs a display: Xvfb is not installed")
    display = f":{70 + os.getpid() % 200}"
    server = subprocess.Popen([xvfb, display, "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
    # a scratch home: the studio's remembered state is not the user's.
    env = dict(os.environ, DISPLAY=display, HOME=str(tmp_path), XDG_DATA_HOME=str(tmp_path))
    env.pop("WAYLAND_DISPLAY", None)
    rrd = tmp_path / "session.rrd"
    try:
        time.sleep(1.0)
        studio = subprocess.Popen(
            [cli, "studio", "--demo", "--record", str(rrd)],
            env=env,
            cwd=tmp_path,
            stderr=subprocess.PIPE,
            text=True,
        )
        part = tmp_path / ".session.rrd.part"
        deadline = time.time() + 60
        while not part.exists() and time.time() < deadline and studio.poll() is None:
            time.sleep(0.2)
        assert part.exists(), "the session was not started"
        # the tour walks the first scenario's task and fine-tunes it.
        time.sleep(20)
        assert studio.poll() is None, studio.stderr.read()
        studio.send_signal(signal.SIGINT)
        _, err = studio.communicate(timeout=120)
    finally:
        server.terminate()
        server.wait(timeout=30)
    assert studio.returncode == 130, err
    assert "interrupted" in err and str(rrd) in err, err
    assert rrd.is_file() and not part.exists()
    stats = _stats(tool, rrd)
    for entity in ("/task/", "/prediction/p", "/world/finger/mesh/", "/studio/events"):
        assert entity in stats, entity
    assert "studio:" in stats
