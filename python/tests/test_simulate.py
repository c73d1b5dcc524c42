"""simulate() runs `spacearm simulate`: the same tables, summary and files."""

import json
import threading
import time
import _thread

import numpy as np
import pandas as pd
import pytest

import spacearm
from conftest import REPO, cli


@pytest.fixture(scope="module")
def capture_cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_capture")
    cli("simulate", "scenarios/capture.yaml", "--out", out)
    return out


def test_capture_succeeds_with_the_cli_metrics(tmp_path, capture_cli):
    result = spacearm.simulate("scenarios/capture.yaml", out=tmp_path)
    summary = result["summary"]
    assert summary["success"] is True and summary["completed"] is True
    want = json.loads((capture_cli / "summary.json").read_text())
    assert summary == want
    assert json.loads((tmp_path / "summary.json").read_text()) == want
    for name in ["state.csv", "timeseries.csv", "fig6.png"]:
        assert (tmp_path / name).stat().st_size > 0, name


@pytest.mark.parametrize("table", ["state", "timeseries"])
def test_tables_are_the_csv_files(tmp_path, capture_cli, table):
    got = spacearm.simulate("scenarios/capture.yaml", backend="generated")[table]
    want = pd.read_csv(capture_cli / f"{table}.csv")
    assert list(got) == list(want.columns)
    for name in want.columns:
        np.testing.assert_array_equal(got[name], want[name].to_numpy(dtype=float), err_msg=name)


def test_plain_scenario_summary(tmp_path):
    result = spacearm.simulate("scenarios/free_drift.yaml", backend="generic")
    assert result["summary"] == {"success": True, "completed": True}
    t = result["state"]["t"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(10.0)
    assert not (tmp_path / "state.csv").exists()


def long_scenario(tmp_path):
    """free_drift.yaml running for an hour of simulated time (3.6 million steps)."""
    text = (REPO / "scenarios" / "free_drift.yaml").read_text()
    text = text.replace("robot: ../robots/", f"robot: {REPO}/robots/")
    text = text.replace("duration: 10.0", "duration: 3600.0")
    text = text.replace("outputs: {decimation: 10}", "outputs: {decimation: 1000}")
    path = tmp_path / "long.yaml"
    path.write_text(text)
    return path


def test_ctrl_c_stops_a_simulation(tmp_path, ctrl_c):
    path = long_scenario(tmp_path)
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    start = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt):
            spacearm.simulate(path)
    finally:
        timer.cancel()
    assert time.monotonic() - start < 5.0


def test_the_gil_is_released(tmp_path):
    """Another Python thread runs while a simulation does."""
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.01)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        spacearm.simulate("scenarios/capture.yaml")
    finally:
        stop.set()
        thread.join()
    assert len(ticks) >= 5
