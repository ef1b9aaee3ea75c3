"""What is grasped: polygons, polyhedral meshes, smooth curves and surfaces, and the built-in catalog."""

from __future__ import annotations

from .base import GraspObject, boundary_wrench_rank
from .catalog import SHAPES, load, parse_spec
from .mesh import MESH_EXTENSIONS, Facet, Mesh, MultiBodyError, load_mesh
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
    "MESH_EXTENSIONS",
    "SHAPES",
    "Curve",
    "Ellipse",
    "Ellipsoid",
    "Facet",
    "FourierCurve",
    "GraspObject",
    "Mesh",
    "MultiBodyError",
    "PeriodicSpline",
    "Polygon",
    "Sphere",
    "Superellipse",
    "Superquadric",
    "Surface",
    "SurfaceOfRevolution",
    "boundary_wrench_rank",
    "load",
    "load_mesh",
    "parse_spec",
    "regular_polygon",
]
