"""Bad input raises ValueError with the CLI's one-line message."""

import pytest

import spacearm
from conftest import REPO, cli_error

ROBOT = "robots/one_arm_6dof.yaml"


def raises(call, *args, **kwargs) -> str:
    with pytest.raises(ValueError) as info:
        call(*args, **kwargs)
    return str(info.value)


def test_missing_robot():
    assert raises(spacearm.Robot, "robots/none.yaml") == cli_error("dynamics", "robots/none.yaml")


def test_invalid_robot(tmp_path):
    text = (REPO / ROBOT).read_text().replace("mass:", "mass: -", 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    message = raises(spacearm.Robot, bad)
    assert message == cli_error("dynamics", bad)
    assert str(bad) in message


def test_robot_not_built_in(tmp_path):
    text = (REPO / ROBOT).read_text().replace("name: one_arm_6dof", "name: not_built_in", 1)
    other = tmp_path / "other.yaml"
    other.write_text(text)
    spacearm.Robot(other)  # the generic backend takes any robot
    assert raises(spacearm.Robot, other, backend="generated") == cli_error(
        "dynamics", other, "--backend", "generated"
    )


def test_bad_backend():
    assert "backend: 'fast'" in raises(spacearm.Robot, ROBOT, backend="fast")
    assert "backend: 'fast'" in raises(spacearm.simulate, "scenarios/capture.yaml", backend="fast")


def test_bad_vectors():
    robot = spacearm.Robot(ROBOT)
    want = cli_error("dynamics", ROBOT, "--q", "1,2").removeprefix("--")
    assert raises(robot.dynamics, [1.0, 2.0]) == want
    assert raises(robot.mass_matrix, [1.0, 2.0]) == want
    q = [0.0] * robot.dof
    eta = [0.0, float("nan")] + [0.0] * (robot.nv - 2)
    want = cli_error("dynamics", ROBOT, "--eta", ",".join(map(str, eta)).replace("nan", "NaN")).removeprefix("--")
    assert raises(robot.dynamics, q, eta) == want
    assert raises(robot.bias, q, eta) == want


def test_bad_scenario(tmp_path):
    assert raises(spacearm.simulate, "scenarios/none.yaml") == cli_error("simulate", "scenarios/none.yaml")
    text = (REPO / "scenarios" / "free_drift.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("robot: ../robots/", f"robot: {REPO}/robots/").replace("duration: 10.0", "duration: -1"))
    message = raises(spacearm.simulate, bad)
    assert message == cli_error("simulate", bad, "--out", tmp_path / "out")
    assert "duration" in message


def test_bad_study(tmp_path):
    study = "scenarios/capture_study.yaml"
    assert raises(spacearm.monte_carlo, study, 0, 1) == cli_error("monte-carlo", study, "--runs", 0, "--seed", 1)
    assert raises(spacearm.monte_carlo, study, 2, 1, threads=0) == cli_error(
        "monte-carlo", study, "--runs", 2, "--seed", 1, "--threads", 0
    )
    plain = "scenarios/free_drift.yaml"
    assert raises(spacearm.monte_carlo, plain, 2, 1) == cli_error(
        "monte-carlo", plain, "--runs", 2, "--seed", 1, "--out", tmp_path / "out"
    )
    assert raises(spacearm.monte_carlo, study, 2, 1, shard="3/2").startswith("shard: ")
    assert raises(spacearm.monte_carlo, study, 2, 1, resume=True).startswith("resume: ")
