#!/usr/bin/env bash
# The Python package's CI (issue 22), self-contained: from a checkout where `cargo test` (or
# `cargo build --no-default-features`) ran, it makes a venv, installs the pinned maturin, numpy,
# pytest and ray from PyPI, builds and installs the package with the README's line
# (`pip install ./python`) in the dev profile (MATURIN_PEP517_ARGS: the extension then reuses
# the headless core's dev build in target/), and runs the pytest suite. Prints its wall time.
# rerun-sdk, at the Rust SDK's version (Cargo.toml's `rerun = "=0.36.3"`), gives the `rerun` tool
# that checks the CLI's recordings (tests/test_rerun_rrd.py: `rerun rrd verify`, `rerun rrd
# stats`); its wheel is 163 MB, its install into a fresh venv measured in docs/python.md.
#
#   bash python/ci.sh               # T2M_VENV=DIR: the venv (default target/python-venv, reused)
#   T2M_RAY=0 bash python/ci.sh     # without ray (its tests are skipped)
#   T2M_RERUN=0 bash python/ci.sh   # without rerun-sdk (the recordings' checks are skipped)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
venv=${T2M_VENV:-target/python-venv}
case $venv in /*) ;; *) venv=$PWD/$venv ;; esac
python=${PYTHON:-python3}
"$python" -c 'import sys; assert sys.version_info >= (3, 9), "task2morph needs Python >= 3.9"'
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
# maturin's build backend runs `maturin` from PATH.
export VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH"
packages=(maturin==1.16.0 numpy==2.4.6 pytest==9.2.0)
if [ "${T2M_RAY:-1}" != 0 ]; then
    packages+=(ray==2.61.0)
fi
if [ "${T2M_RERUN:-1}" != 0 ]; then
    packages+=(rerun-sdk==0.36.3)
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check "${packages[@]}"
# The README's install line; --no-build-isolation uses the maturin installed above (no
# download per build), --force-reinstall picks up a changed extension.
MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/pip" install --quiet --disable-pip-version-check \
    --no-build-isolation --force-reinstall --no-deps ./python
# The CLI the tests compare with: the one `cargo test` built, if there.
export T2M_BIN=${T2M_BIN:-$PWD/target/debug/task2morph}
[ -x "$T2M_BIN" ] || unset T2M_BIN
# From the repository root, by pytest's own script: `python -m` run inside python/ would put the
# source package python/task2morph (no built extension in a fresh clone) ahead of the installed one.
"$venv/bin/pytest" -q python/tests
echo "python/ci.sh: $(($(date +%s) - start)) s wall"
