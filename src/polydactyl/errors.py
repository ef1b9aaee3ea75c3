"""The polydactyl error hierarchy.

Every error the library raises on purpose is a :class:`PolydactylError`. Bad *input* (wrong shapes,
NaN, negative friction, ...) is an :class:`InvalidInputError`, which is also a :class:`ValueError`; bad
*geometry* (an object that admits no answer, a degenerate configuration) is a
:class:`DegenerateGeometryError`; a numerical solver that fails is a :class:`SolverError` (also a
:class:`RuntimeError`) carrying the solver's own message. Messages say what is wrong and how to fix it.
The command-line tool maps every :class:`PolydactylError` to exit code 2 and a one-line message.
"""

from __future__ import annotations

__all__ = [
    "DegenerateGeometryError",
    "InfeasibleError",
    "InvalidInputError",
    "MissingDependencyError",
    "NoGraspExists",
    "PolydactylError",
    "SolverError",
]


class PolydactylError(Exception):
    """Base class of every error raised on purpose by polydactyl."""


class InvalidInputError(PolydactylError, ValueError):
    """Input of the wrong shape, type or value (NaN, negative mu, non-unit normals, ...)."""


class DegenerateGeometryError(PolydactylError, ValueError):
    """Input that is well formed but geometrically degenerate for the question asked."""


class InfeasibleError(PolydactylError, ValueError):
    """A construction that provably has no solution for this input."""


class NoGraspExists(InfeasibleError):
    """A proof that no grasp of the kind asked for exists, as opposed to a search that found none.

    An exceptional object has no frictionless closure grasp (Mishra, Schwartz and Sharir 1987). The command
    line and datasets report it as a result (exit 0, ``"exists": false``), not a failure.
    """


class SolverError(PolydactylError, RuntimeError):
    """A numerical solver failed; the message keeps the solver's own words.

    Parameters
    ----------
    message : str
        What polydactyl was doing and what the solver said.
    solver_status : str, optional
        The solver's raw status string, kept for diagnosis.
    """

    def __init__(self, message: str, solver_status: str | None = None) -> None:
        super().__init__(message)
        self.solver_status = solver_status


class MissingDependencyError(PolydactylError, ImportError):
    """An optional dependency is needed for this feature; the message names the extra to install."""
