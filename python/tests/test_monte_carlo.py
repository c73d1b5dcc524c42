"""monte_carlo() runs `spacearm monte-carlo`: the same rows and summary."""

import csv
import json
import threading
import _thread

import numpy as np
import pandas as pd
import pytest

import spacearm
from conftest import cli

STUDY = "scenarios/capture_study.yaml"
RUNS, SEED = 6, 7


@pytest.fixture(scope="module")
def study_cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_study")
    cli("monte-carlo", STUDY, "--runs", RUNS, "--seed", SEED, "--threads", 2, "--out", out)
    return out


def test_rows_equal_runs_csv(study_cli):
    result = spacearm.monte_carlo(STUDY, RUNS, SEED, threads=2)
    with open(study_cli / "runs.csv", newline="") as f:
        want = list(csv.DictReader(f))
    runs = result["runs"]
    assert list(runs) == list(want[0])
    assert list(runs["run"]) == list(range(RUNS))
    assert runs["reason"] == [row["reason"] for row in want]
    assert list(runs["success"]) == [row["success"] == "true" for row in want]
    for name in runs:
        if name in ("reason", "success"):
            continue
        expected = [float(row[name]) if row[name] else np.nan for row in want]
        np.testing.assert_array_equal(runs[name], expected, err_msg=name)
    assert result["summary"] == json.loads((study_cli / "summary.json").read_text())

    frame = pd.DataFrame(runs)
    assert frame.shape == (RUNS, len(want[0]))
    assert frame["success"].dtype == bool


def test_out_writes_the_cli_files(tmp_path, study_cli):
    spacearm.monte_carlo(STUDY, RUNS, SEED, threads=1, out=tmp_path)
    for name in ["runs.csv", "summary.json", "study.json"]:
        assert (tmp_path / name).read_bytes() == (study_cli / name).read_bytes(), name
    assert sorted(p.name for p in tmp_path.glob("*.png")) == sorted(p.name for p in study_cli.glob("*.png"))


def test_shards_and_resume(tmp_path):
    whole = spacearm.monte_carlo(STUDY, RUNS, SEED)["runs"]
    shard = spacearm.monte_carlo(STUDY, RUNS, SEED, shard="1/2", out=tmp_path)["runs"]
    assert list(shard["run"]) == [1, 3, 5]
    np.testing.assert_array_equal(shard["momentum_error"], whole["momentum_error"][1::2])
    again = spacearm.monte_carlo(STUDY, RUNS, SEED, shard="1/2", out=tmp_path, resume=True)["runs"]
    np.testing.assert_array_equal(again["momentum_error"], shard["momentum_error"])


def test_ctrl_c_stops_a_study(tmp_path, ctrl_c):
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            spacearm.monte_carlo(STUDY, 2000, SEED, threads=2, out=tmp_path)
    finally:
        timer.cancel()
    with open(tmp_path / "runs.csv") as f:
        done = len(f.readlines()) - 1
    assert 0 < done < 2000
