"""Shared fixtures: the pkmlab program (PKMLAB_EXE, set by ctest), the source tree, and runs of
the program whose result files the bindings are compared with."""

import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("PKMLAB_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CONFIGS = SOURCE / "experiments" / "configs"


@pytest.fixture(scope="session")
def exe():
    path = os.environ.get("PKMLAB_EXE")
    if not path or not os.path.exists(path):
        pytest.skip("PKMLAB_EXE (the pkmlab program) is not set")
    return path


def run_cli(exe, *args, check=True):
    """Runs `pkmlab ARGS`; returns the CompletedProcess (text)."""
    p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"pkmlab {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def cli_error(exe, *args):
    """The message of a failing pkmlab command, without its 'pkmlab: error: ' prefix."""
    p = run_cli(exe, *args, check=False)
    assert p.returncode == 1, (p.returncode, p.stderr)
    prefix = "pkmlab: error: "
    line = [ln for ln in p.stderr.splitlines() if ln.startswith(prefix)][-1]
    return line[len(prefix):]
