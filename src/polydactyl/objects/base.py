"""What every graspable object offers, whatever its kind."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError

__all__ = ["MESH_EXTENSIONS", "GraspObject", "boundary_wrench_rank", "make_rng"]

MESH_EXTENSIONS = (".stl", ".obj", ".ply", ".off", ".glb")
"""The mesh file formats read (by trimesh)."""


@runtime_checkable
class GraspObject(Protocol):
    """The protocol of polygons, meshes, smooth curves and smooth surfaces.

    Attributes
    ----------
    dimension : int
        2 (planar) or 3 (spatial).
    kind : str
        ``polygon``, ``mesh``, ``curve`` or ``surface``.
    name : str
        The spec string or file it came from.
    centroid : (d,) float
        Centre of mass of the uniform solid (area centroid in 2D), the default torque reference.
    largest_radius : float
        Largest distance from the centroid to the boundary, the default torque scale.
    """

    dimension: int
    kind: str
    name: str

    @property
    def centroid(self) -> FloatArray: ...  # noqa: D102

    @property
    def largest_radius(self) -> float: ...  # noqa: D102

    @property
    def exceptional(self) -> bool: ...  # noqa: D102

    def sample_boundary(  # noqa: D102
        self, n: int, *, seed: int | np.random.Generator | None = None
    ) -> tuple[FloatArray, FloatArray]: ...

    def info(self) -> dict[str, Any]: ...  # noqa: D102


def make_rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    """Return a numpy Generator from a seed, a Generator, or None (fresh entropy)."""
    from .._validate import make_rng as _make

    return _make(seed)


def check_count(n: Any) -> int:
    """Validate a sample count."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInputError(f"the number of samples must be a positive integer, got {n!r}")
    return int(n)


def boundary_wrench_rank(
    points: FloatArray, normals: FloatArray, centroid: FloatArray, scale: float, rel_tol: float = 1e-6
) -> int:
    """Numerical rank of the frictionless wrench set of boundary samples.

    An object whose boundary wrenches span fewer than D dimensions (disc, surfaces of revolution, infinite
    prisms) admits no frictionless force-closure grasp (docs/theory.md, section 5).

    Parameters
    ----------
    points, normals : (n, d) float
        Boundary samples with inward normals.
    centroid : (d,) float
    scale : float
        Torque scale (largest radius).
    rel_tol : float
        Singular values below ``rel_tol`` times the largest count as zero. Sampled curved boundaries are
        exact to rounding, so the default is generous.

    Returns
    -------
    int
    """
    rel = (points - centroid) / scale
    if points.shape[1] == 2:
        tau = (rel[:, 0] * normals[:, 1] - rel[:, 1] * normals[:, 0])[:, None]
    else:
        tau = np.cross(rel, normals)
    W = np.concatenate([normals, tau], axis=1)
    s = np.linalg.svd(W / np.sqrt(len(W)), compute_uv=False)
    return int(np.sum(s > rel_tol * s[0]))
