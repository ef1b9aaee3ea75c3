"""polydactyl: the computational geometry of multi-finger robot grasping.

Contacts, friction cones and wrench spaces in 2D and 3D; certified equilibrium and force-closure decisions
with margins and certificates. See ``docs/`` and the project's THEORY notes for the mathematics.
"""

from __future__ import annotations

from ._tol import DEFAULT_TOLERANCES, Tolerances
from .closure import ClosureResult, EquilibriumResult, equilibrium, force_closure
from .contact import ConeModel, ContactSet, friction_edges, parse_cone, tangent_basis
from .convex import Reduction, caratheodory, conic_caratheodory, steinitz
from .errors import (
    DegenerateGeometryError,
    InfeasibleError,
    InvalidInputError,
    MissingDependencyError,
    PolydactylError,
    SolverError,
)
from .fingers import FingerSize
from .grippers import GripperPoses, GripperSpec, HandSpec, gripper_poses, hand_poses, load_gripper
from .objects import (
    Ellipse,
    Ellipsoid,
    Facet,
    FourierCurve,
    Mesh,
    MultiBodyError,
    PeriodicSpline,
    Polygon,
    Sphere,
    Superellipse,
    Superquadric,
    SurfaceOfRevolution,
    load,
)
from .physics import PhysicsSettings, Verification, verify, verify_passive
from .quality import (
    QualityResult,
    Retention,
    epsilon,
    grasp_matrix,
    min_singular_value,
    resistance,
    retention,
    volume,
)
from .reactive import EnclosingTriangle, grope, min_enclosing_triangle, parallel_jaw
from .synthesis import Grip, Plan, PlannedGrasp, grip, plan
from .wrench import cross2, hat, wrench, wrench_map

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_TOLERANCES",
    "Ellipse",
    "Ellipsoid",
    "EnclosingTriangle",
    "Facet",
    "FingerSize",
    "GripperPoses",
    "GripperSpec",
    "HandSpec",
    "FourierCurve",
    "Grip",
    "Mesh",
    "MultiBodyError",
    "PeriodicSpline",
    "PhysicsSettings",
    "Polygon",
    "Sphere",
    "Superellipse",
    "Superquadric",
    "SurfaceOfRevolution",
    "ClosureResult",
    "ConeModel",
    "ContactSet",
    "DegenerateGeometryError",
    "EquilibriumResult",
    "InfeasibleError",
    "InvalidInputError",
    "MissingDependencyError",
    "Plan",
    "gripper_poses",
    "hand_poses",
    "load_gripper",
    "PlannedGrasp",
    "PolydactylError",
    "QualityResult",
    "Retention",
    "Reduction",
    "SolverError",
    "Tolerances",
    "Verification",
    "__version__",
    "caratheodory",
    "conic_caratheodory",
    "cross2",
    "epsilon",
    "equilibrium",
    "force_closure",
    "friction_edges",
    "grasp_matrix",
    "grope",
    "grip",
    "hat",
    "load",
    "min_enclosing_triangle",
    "min_singular_value",
    "parallel_jaw",
    "plan",
    "resistance",
    "retention",
    "parse_cone",
    "steinitz",
    "tangent_basis",
    "verify",
    "verify_passive",
    "volume",
    "wrench",
    "wrench_map",
]
