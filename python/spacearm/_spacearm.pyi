"""Type stubs of the native module ``spacearm._spacearm``."""

from os import PathLike
from typing import Any, Literal, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_Vector = Union[npt.ArrayLike, list[float]]
_Backend = Literal["generic", "generated"]
_Array = npt.NDArray[np.float64]

class TipJacobians(TypedDict):
    """The Jacobians of one arm's tip: twist = Jb [v0; w0] + Jm qdot."""

    name: str
    jacobian_base: _Array
    """Jb, 6 x 6."""
    jacobian_joints: _Array
    """Jm, 6 x n_arm."""

class Dynamics(TypedDict):
    """The document of ``spacearm dynamics`` (SPEC section 6)."""

    robot: str
    backend: str
    dof: int
    q: _Array
    eta: _Array
    mass_matrix: _Array
    """M(q), nv x nv."""
    bias: _Array
    """C(q, eta), nv: M eta' + C = [F0; T0; tau]."""
    mass_matrix_derivative: _Array
    """dM/dq_k for every joint k, n x nv x nv."""
    arms: list[TipJacobians]

class Simulation(TypedDict):
    """What :func:`simulate` gives back."""

    state: dict[str, _Array]
    """The columns of ``state.csv``."""
    timeseries: dict[str, _Array]
    """The columns of ``timeseries.csv`` (NaN: an empty cell)."""
    summary: dict[str, Any]
    """``summary.json`` of a capture; else ``success``, ``completed``, ``reason``."""

class Study(TypedDict):
    """What :func:`monte_carlo` gives back."""

    runs: dict[str, Any]
    """The columns of ``runs.csv``: ``run`` (int64), parameters (float64),
    ``success`` (bool), ``reason`` (list of str), metrics (float64, NaN when
    not reached)."""
    summary: dict[str, Any]
    """``summary.json``."""

class Robot:
    """A robot description (YAML) with one dynamics backend.

    ``backend="generic"`` evaluates the explicit model at run time;
    ``"generated"`` runs the code generated at build time for the robots of
    ``robots/`` (``ValueError`` for another robot). Vectors follow SPEC
    section 3: q has n joint angles (rad), eta = [v0, w0, qdot] has 6 + n
    velocities with v0, w0 in base-frame components.
    """

    name: str
    """The robot's name."""
    dof: int
    """Number of joints n."""
    nv: int
    """Number of velocities, 6 + n."""
    arms: list[str]
    """The arms' names, in joint order."""
    backend: str
    """The backend's name."""

    def __init__(self, path: _Path, backend: _Backend = "generic") -> None: ...
    def dynamics(self, q: Optional[_Vector] = None, eta: Optional[_Vector] = None) -> Dynamics:
        """Everything ``spacearm dynamics`` prints, at (q, eta); zeros where omitted."""
    def mass_matrix(self, q: _Vector) -> _Array:
        """The mass matrix M(q), nv x nv."""
    def bias(self, q: _Vector, eta: _Vector) -> _Array:
        """The bias C(q, eta), nv values: M eta' + C = [F0; T0; tau]."""
    def tip_jacobians(self, q: _Vector) -> list[TipJacobians]:
        """Per arm, the tip's Jacobians Jb (6 x 6) and Jm (6 x n_arm)."""

def simulate(scenario_path: _Path, out: Optional[_Path] = None, backend: Optional[_Backend] = None) -> Simulation:
    """Runs a scenario like ``spacearm simulate`` (a capture if it has a target).

    ``out`` also writes the command's files there (CSV, PNG, ``summary.json``).
    ``backend`` defaults to ``"generated"``, like the command. A run that stops
    early is no exception: ``summary["completed"]`` is false and
    ``summary["reason"]`` says why. Bad input raises ``ValueError``; Ctrl-C
    stops the run (``KeyboardInterrupt``).
    """

def monte_carlo(
    study_path: _Path,
    runs: int,
    seed: int,
    threads: Optional[int] = None,
    out: Optional[_Path] = None,
    resume: bool = False,
    shard: Optional[str] = None,
    backend: Optional[_Backend] = None,
    run_timeout: Optional[float] = None,
    max_steps: Optional[int] = None,
) -> Study:
    """Runs a Monte-Carlo study like ``spacearm monte-carlo``.

    Runs 0..runs-1 with seed ``seed`` on ``threads`` threads (default: one per
    core). ``out`` also writes the command's files there (``runs.csv``,
    ``summary.json``, ``study.json``, plots); ``resume=True`` continues the
    study in ``out``; ``shard="i/N"`` runs the runs k with k % N == i.
    ``run_timeout`` (s) and ``max_steps`` limit one run. Bad input raises
    ``ValueError``; Ctrl-C stops the study after the runs under way
    (``KeyboardInterrupt``; with ``out``, ``resume=True`` continues it).
    """
