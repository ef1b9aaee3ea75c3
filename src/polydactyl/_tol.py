"""Tolerances: one frozen dataclass, passed explicitly (no mutable globals).

All tolerances are relative to the problem's own scale: wrenches are whitened (orthonormalised) before any
decision, so the decision tolerances act on scale-free quantities.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from .errors import InvalidInputError

__all__ = ["DEFAULT_TOLERANCES", "Tolerances"]


@dataclass(frozen=True)
class Tolerances:
    """Numerical tolerances used by the decisions.

    Parameters
    ----------
    boundary : float
        Half-width of the band around zero in which a margin is reported as ``boundary`` (neither a clear
        yes nor a clear no). Margins are scale-free (see :func:`polydactyl.force_closure`). Default ``1e-7``,
        comfortably above the ~1e-9 feasibility noise of the LP solvers we compare against.
    rank : float
        Relative threshold on the singular values (or Gram–Schmidt residuals) of the wrench matrix below which
        a direction is treated as missing: the wrench set has rank < D. Default ``1e-9``.
    unit_normal : float
        Accepted deviation of ``|n|`` from 1 before a normal counts as non-unit. Default ``1e-6``.
    duplicate : float
        Two contacts closer than ``duplicate * scale`` (scale = largest distance between contact points; the
        bounding-box diagonal beyond 64 contacts) with
        normals closer than ``duplicate`` are duplicates. Default ``1e-9``.
    pivot : float
        Smallest magnitude accepted as a simplex pivot, on whitened data. Default ``1e-11``.
    optimality : float
        Reduced-cost tolerance of the simplex method, on whitened data. Default ``1e-11``.
    feasibility : float
        Residual accepted as zero when checking that a phase-one problem is feasible. Default ``1e-9``.
    geometry : float
        Relative tolerance of geometric validity checks on objects (repeated or collinear vertices,
        degenerate faces, coplanarity), as a fraction of the object's size. Default ``1e-9``.
    """

    boundary: float = 1e-7
    rank: float = 1e-9
    unit_normal: float = 1e-6
    duplicate: float = 1e-9
    pivot: float = 1e-11
    optimality: float = 1e-11
    feasibility: float = 1e-9
    geometry: float = 1e-9

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (v >= 0.0) or v != v \
                    or v == float("inf"):
                raise InvalidInputError(
                    f"Tolerances.{f.name} must be a finite non-negative number, got {v!r}"
                )
            hi = _UPPER[f.name]
            if v > hi or (f.name == "boundary" and v >= hi):
                raise InvalidInputError(
                    f"Tolerances.{f.name} = {v!r} is out of range: it is relative, so it must be "
                    f"{'below' if f.name == 'boundary' else 'at most'} {hi:g} (default {f.default!r}); a "
                    "tolerance that large would make decisions (and their certificates) meaningless"
                )


# the largest meaningful value of each (relative) tolerance
_UPPER = {"boundary": 1.0, "rank": 1e-3, "unit_normal": 0.1, "duplicate": 1e-3, "pivot": 1e-6,
          "optimality": 1e-6, "feasibility": 1e-4, "geometry": 1e-3}


DEFAULT_TOLERANCES = Tolerances()
