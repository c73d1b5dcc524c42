"""spacearm: dynamics, impedance control and capture simulation of multi-arm
free-flying space robots, from Python.

The functions run the library code of the ``spacearm`` command line and give
back its numbers as numpy arrays:

- :class:`Robot` -- a robot description with a dynamics backend:
  ``dynamics(q, eta)`` (everything ``spacearm dynamics`` prints),
  ``mass_matrix(q)``, ``bias(q, eta)``, ``tip_jacobians(q)``;
- :func:`simulate` -- ``spacearm simulate``: the columns of ``state.csv`` and
  ``timeseries.csv`` and the summary (``summary.json`` of a capture);
- :func:`monte_carlo` -- ``spacearm monte-carlo``: the columns of
  ``runs.csv`` (``pandas.DataFrame(result["runs"])``) and ``summary.json``.

Bad input raises ``ValueError`` with the command line's one-line message;
simulations and studies release the GIL and stop on Ctrl-C
(``KeyboardInterrupt``).
"""

from ._spacearm import Robot, monte_carlo, simulate

__all__ = ["Robot", "simulate", "monte_carlo"]
