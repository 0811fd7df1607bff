"""Closed-loop runs, Table 2 and Monte Carlo from Python against the program's result files
(the same configuration through both: the same numbers, bit for bit), a configuration as a dict
against the same file, and the GIL released while C++ runs."""

import csv
import json
import os
import re
import threading
import time
import tomllib

import numpy as np
import pytest

import pkmlab
from conftest import CONFIGS, run_cli

SERIES = ["xd", "x", "e", "edot"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def small_table2(tmp_path):
    """table2.toml with one factor (a fast Table 2; every controller section is used by a row)."""
    text = (CONFIGS / "table2.toml").read_text()
    text = re.sub(r"(?m)^uncertainty_factors = .*$", "uncertainty_factors = [0.8]", text)
    path = tmp_path / "table2_small.toml"
    path.write_text(text)
    return path


def test_simulate_matches_the_program_and_a_dict_matches_its_file(exe, tmp_path):
    config = CONFIGS / "simulate_pbrc.toml"
    run_cli(exe, "simulate", "--config", config, "--out", tmp_path / "cli")
    run = pkmlab.simulate(config)
    assert run["ok"]
    assert run["metrics"] == json.loads((tmp_path / "cli" / "metrics.json").read_text())
    header, rows = read_csv(tmp_path / "cli" / "timeseries.csv")
    table = np.array(rows, dtype=float)
    assert np.array_equal(run["t"], table[:, header.index("t")])
    for name in SERIES:
        cols = [header.index(f"{name}_{a}") for a in "xyz"]
        assert np.array_equal(run[name], table[:, cols]), name
    assert np.array_equal(run["f"], table[:, [header.index(f"f{i}") for i in (1, 2, 3)]])
    # The same configuration as a dict (tomllib), and an override.
    with open(config, "rb") as f:
        as_dict = tomllib.load(f)
    assert pkmlab.simulate(as_dict)["metrics"] == run["metrics"]
    other = pkmlab.simulate(as_dict, factor=1.2)
    assert other["metrics"]["uncertainty_factor"] == 1.2
    assert other["metrics"]["e_max_mm"] != run["metrics"]["e_max_mm"]


def test_table2_matches_the_program(exe, tmp_path):
    config = small_table2(tmp_path)
    run_cli(exe, "table2", "--config", config, "--out", tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "table2.json").read_text())
    rows = pkmlab.table2(config, timeseries=True)
    with open(config, "rb") as f:
        assert [r["key"] for r in rows] == tomllib.load(f)["table2"]["rows"]
    for r, c in zip(rows, cli):
        ts = r.pop("timeseries")
        assert r == c
        header, data = read_csv(tmp_path / "cli" / "timeseries" / f"{c['key']}_0.8.csv")
        assert np.array_equal(ts["e"], np.array(data, dtype=float)[:, [header.index(f"e_{a}") for a in "xyz"]])


def test_montecarlo_matches_the_programs_trials_csv_for_any_number_of_threads(exe, tmp_path):
    config = CONFIGS / "montecarlo_default.toml"
    run_cli(exe, "montecarlo", "--config", config, "--trials", 2, "--jobs", 1, "--no-robust-design",
            "--no-figures", "--out", tmp_path / "cli")
    header, rows = read_csv(tmp_path / "cli" / "trials.csv")
    one = pkmlab.montecarlo(config, trials=2, jobs=1)
    two = pkmlab.montecarlo(config, trials=2, jobs=2)
    assert one["columns"] == header and one["trials"] == 2
    assert len(one["rows"]["trial"]) == 2 * len(one["controllers"]) == len(rows)
    for i, name in enumerate(header):
        py, cells = one["rows"][name], [r[i] for r in rows]
        if py.dtype.kind == "U":
            assert list(py) == cells, name
        else:
            expected = np.array([float(c) if c else np.nan for c in cells])
            assert np.array_equal(py, expected, equal_nan=True), name
        assert np.array_equal(two["rows"][name], py, equal_nan=py.dtype.kind == "f"), name
    assert set(one["rows"]["status"]) <= {"ok", "failed"}


def test_montecarlo_study_writes_the_programs_files(tmp_path):
    out = tmp_path / "mc"
    summary = pkmlab.montecarlo_study(CONFIGS / "montecarlo_default.toml", str(out), trials=2,
                                      jobs=2, robust_design=False, figures=False)
    assert summary == json.loads((out / "summary.json").read_text())
    for f in ("trials.csv", "summary.md", "run.json"):
        assert (out / f).exists(), f
    header, rows = read_csv(out / "trials.csv")
    mem = pkmlab.montecarlo(CONFIGS / "montecarlo_default.toml", trials=2, jobs=1)
    assert list(mem["rows"]["e_max_mm"]) == [float(r[header.index("e_max_mm")]) for r in rows]


def test_gil_is_released_while_cpp_runs():
    """While a study runs in C++ on another thread, this (main) thread keeps running Python: it
    could not if the run held the GIL. (A FIFO as the configuration, the earlier probe, is now
    refused before reading: configurations must be regular files.)"""
    result = {}
    worker = threading.Thread(target=lambda: result.update(
        pkmlab.montecarlo(CONFIGS / "montecarlo_default.toml", trials=60, jobs=1)))
    start = time.monotonic()
    worker.start()
    ticks = 0
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    elapsed = time.monotonic() - start
    worker.join()
    assert "rows" in result
    # At one tick per ~1 ms, a run of `elapsed` seconds that let go of the GIL gives about
    # 1000 elapsed ticks; one that held it, a handful.
    assert elapsed > 0.05, elapsed
    assert ticks > 0.2 * 1000 * elapsed, (ticks, elapsed)