"""Shared fixtures: the CLI binary built by cargo (or the module's own CLI) and scratch dirs."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cli_command():
    """The task2morph program: $T2M_BIN, target/debug/task2morph, else `python -m task2morph`."""
    env = os.environ.get("T2M_BIN")
    if env:
        return [env]
    built = REPO / "target" / "debug" / "task2morph"
    if built.is_file():
        return [str(built)]
    return [sys.executable, "-m", "task2morph"]


@pytest.fixture
def run_cli():
    """Runs the task2morph program with arguments; returns the CompletedProcess."""

    def run(*args, check=True):
        p = subprocess.run(cli_command() + [str(a) for a in args], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"{args} failed: {p.stderr}")
        return p

    return run
