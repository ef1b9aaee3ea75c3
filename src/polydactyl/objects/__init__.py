"""What is grasped: polygons, polyhedral meshes, smooth curves and surfaces, and the built-in catalog."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "GraspObject": ".base",
    "boundary_wrench_rank": ".base",
    "SHAPES": ".catalog",
    "load": ".catalog",
    "parse_spec": ".catalog",
    "Facet": ".mesh",
    "MESH_EXTENSIONS": ".base",
    "Mesh": ".mesh",
    "MultiBodyError": ".mesh",
    "load_mesh": ".mesh",
    "Polygon": ".polygon",
    "regular_polygon": ".polygon",
    "Curve": ".smooth",
    "Ellipse": ".smooth",
    "Ellipsoid": ".smooth",
    "FourierCurve": ".smooth",
    "PeriodicSpline": ".smooth",
    "Sphere": ".smooth",
    "Superellipse": ".smooth",
    "Superquadric": ".smooth",
    "Surface": ".smooth",
    "SurfaceOfRevolution": ".smooth",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

if TYPE_CHECKING:
    from .base import MESH_EXTENSIONS, GraspObject, boundary_wrench_rank
    from .catalog import SHAPES, load, parse_spec
    from .mesh import Facet, Mesh, MultiBodyError, load_mesh
    from .polygon import Polygon, regular_polygon
    from .smooth import (
        Curve,
        Ellipse,
        Ellipsoid,
        FourierCurve,
        PeriodicSpline,
        Sphere,
        Superellipse,
        Superquadric,
        Surface,
        SurfaceOfRevolution,
    )

__all__ = [
    "boundary_wrench_rank",
    "Curve",
    "Ellipse",
    "Ellipsoid",
    "Facet",
    "FourierCurve",
    "GraspObject",
    "load",
    "load_mesh",
    "Mesh",
    "MESH_EXTENSIONS",
    "MultiBodyError",
    "parse_spec",
    "PeriodicSpline",
    "Polygon",
    "regular_polygon",
    "SHAPES",
    "Sphere",
    "Superellipse",
    "Superquadric",
    "Surface",
    "SurfaceOfRevolution",
]
