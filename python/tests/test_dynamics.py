"""Robot.dynamics and friends equal `spacearm dynamics` for every shipped robot."""

import numpy as np
import pytest

import spacearm
from conftest import REPO, cli_json

ROBOTS = sorted(p.relative_to(REPO) for p in (REPO / "robots").glob("*.yaml"))


def state(robot):
    """A state away from zero (no symmetry hides a wrong term)."""
    q = np.linspace(-0.7, 0.9, robot.dof)
    eta = np.linspace(0.3, -0.4, robot.nv)
    return q, eta


def as_arg(values):
    return ",".join(repr(float(x)) for x in values)


def test_every_robot_is_tested():
    assert len(ROBOTS) >= 3


@pytest.mark.parametrize("backend", ["generic", "generated"])
@pytest.mark.parametrize("path", ROBOTS, ids=str)
def test_dynamics_equals_cli_json(path, backend):
    robot = spacearm.Robot(path, backend=backend)
    q, eta = state(robot)
    got = robot.dynamics(q, eta)
    want = cli_json("dynamics", path, "--backend", backend, "--q", as_arg(q), "--eta", as_arg(eta))
    assert set(got) == set(want)
    assert (got["robot"], got["backend"], got["dof"]) == (want["robot"], want["backend"], want["dof"])
    assert robot.name == want["robot"] and robot.dof == want["dof"] and robot.nv == want["dof"] + 6
    for key in ["q", "eta", "mass_matrix", "bias", "mass_matrix_derivative"]:
        assert got[key].dtype == np.float64
        np.testing.assert_array_equal(got[key], np.array(want[key]), err_msg=key)
    assert got["mass_matrix"].shape == (robot.nv, robot.nv)
    assert got["mass_matrix_derivative"].shape == (robot.dof, robot.nv, robot.nv)
    assert robot.arms == [a["name"] for a in want["arms"]]
    for g, w in zip(got["arms"], want["arms"]):
        assert g["name"] == w["name"]
        np.testing.assert_array_equal(g["jacobian_base"], np.array(w["jacobian_base"]))
        np.testing.assert_array_equal(g["jacobian_joints"], np.array(w["jacobian_joints"]))


@pytest.mark.parametrize("path", ROBOTS, ids=str)
def test_parts_equal_the_whole(path):
    robot = spacearm.Robot(path, backend="generated")
    q, eta = state(robot)
    whole = robot.dynamics(list(q), list(eta))
    np.testing.assert_array_equal(robot.mass_matrix(q), whole["mass_matrix"])
    np.testing.assert_array_equal(robot.bias(q, eta), whole["bias"])
    for part, arm in zip(robot.tip_jacobians(q), whole["arms"]):
        assert part["name"] == arm["name"]
        np.testing.assert_array_equal(part["jacobian_base"], arm["jacobian_base"])
        np.testing.assert_array_equal(part["jacobian_joints"], arm["jacobian_joints"])


def test_zero_state_by_default():
    robot = spacearm.Robot("robots/one_arm_6dof.yaml")
    np.testing.assert_array_equal(robot.dynamics()["bias"], np.zeros(robot.nv))
    assert "one_arm_6dof" in repr(robot)
