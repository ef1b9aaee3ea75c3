"""polydactyl: the computational geometry of multi-finger robot grasping.

Contacts, friction cones and wrench spaces in 2D and 3D; certified equilibrium and force-closure decisions
with margins and certificates. The mathematics is in ``docs/theory.md``; the papers in ``docs/references.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._lazy import attach

__version__ = "0.1.0"

_WHERE = {
    "DEFAULT_TOLERANCES": "._tol",
    "Tolerances": "._tol",
    "ClosureResult": ".closure",
    "EquilibriumResult": ".closure",
    "equilibrium": ".closure",
    "force_closure": ".closure",
    "ConeModel": ".contact",
    "ContactSet": ".contact",
    "friction_edges": ".contact",
    "parse_cone": ".contact",
    "tangent_basis": ".contact",
    "Reduction": ".convex",
    "caratheodory": ".convex",
    "conic_caratheodory": ".convex",
    "steinitz": ".convex",
    "DegenerateGeometryError": ".errors",
    "InfeasibleError": ".errors",
    "InvalidInputError": ".errors",
    "MissingDependencyError": ".errors",
    "NoGraspExists": ".errors",
    "PolydactylError": ".errors",
    "SolverError": ".errors",
    "FingerSize": ".fingers",
    "GripperPoses": ".grippers",
    "GripperSpec": ".grippers",
    "HandSpec": ".grippers",
    "gripper_poses": ".grippers",
    "hand_poses": ".grippers",
    "load_gripper": ".grippers",
    "Ellipse": ".objects",
    "Ellipsoid": ".objects",
    "Facet": ".objects",
    "FourierCurve": ".objects",
    "Mesh": ".objects",
    "MultiBodyError": ".objects",
    "PeriodicSpline": ".objects",
    "Polygon": ".objects",
    "Sphere": ".objects",
    "Superellipse": ".objects",
    "Superquadric": ".objects",
    "SurfaceOfRevolution": ".objects",
    "load": ".objects",
    "CertifiedTolerances": ".robust",
    "Perturbation": ".robust",
    "RobustEpsilon": ".robust",
    "PerturbedGrasps": ".robust",
    "perturb": ".robust",
    "certified_tolerances": ".robust",
    "robust_epsilon": ".robust",
    "PhysicsSettings": ".physics",
    "Verification": ".physics",
    "verify": ".physics",
    "verify_passive": ".physics",
    "QualityResult": ".quality",
    "Retention": ".quality",
    "epsilon": ".quality",
    "grasp_matrix": ".quality",
    "min_singular_value": ".quality",
    "resistance": ".quality",
    "retention": ".quality",
    "volume": ".quality",
    "EnclosingTriangle": ".reactive",
    "grope": ".reactive",
    "min_enclosing_triangle": ".reactive",
    "parallel_jaw": ".reactive",
    "Grip": ".synthesis",
    "Plan": ".synthesis",
    "PlannedGrasp": ".synthesis",
    "grip": ".synthesis",
    "plan": ".synthesis",
    "cross2": ".wrench",
    "hat": ".wrench",
    "wrench_map": ".wrench",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

# ``icr`` and ``wrench`` are both submodules and functions: imported now, so that importing the submodule
# later (which binds the package attribute to the module) cannot shadow the function. They cost numpy only.
from .icr import icr  # noqa: E402
from .wrench import wrench  # noqa: E402

if TYPE_CHECKING:
    from ._tol import DEFAULT_TOLERANCES, Tolerances
    from .closure import ClosureResult, EquilibriumResult, equilibrium, force_closure
    from .contact import ConeModel, ContactSet, friction_edges, parse_cone, tangent_basis
    from .convex import Reduction, caratheodory, conic_caratheodory, steinitz
    from .errors import (
        DegenerateGeometryError,
        InfeasibleError,
        InvalidInputError,
        MissingDependencyError,
        NoGraspExists,
        PolydactylError,
        SolverError,
    )
    from .fingers import FingerSize
    from .grippers import GripperPoses, GripperSpec, HandSpec, gripper_poses, hand_poses, load_gripper
    from .icr import icr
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
    from .robust import (
        CertifiedTolerances,
        Perturbation,
        PerturbedGrasps,
        RobustEpsilon,
        certified_tolerances,
        perturb,
        robust_epsilon,
    )
    from .synthesis import Grip, Plan, PlannedGrasp, grip, plan
    from .wrench import cross2, hat, wrench, wrench_map

__all__ = [
    "__version__",
    "caratheodory",
    "ClosureResult",
    "ConeModel",
    "conic_caratheodory",
    "ContactSet",
    "cross2",
    "DEFAULT_TOLERANCES",
    "DegenerateGeometryError",
    "Ellipse",
    "Ellipsoid",
    "EnclosingTriangle",
    "epsilon",
    "equilibrium",
    "EquilibriumResult",
    "Facet",
    "FingerSize",
    "force_closure",
    "FourierCurve",
    "friction_edges",
    "grasp_matrix",
    "Grip",
    "grip",
    "gripper_poses",
    "GripperPoses",
    "GripperSpec",
    "grope",
    "hand_poses",
    "HandSpec",
    "hat",
    "icr",
    "InfeasibleError",
    "InvalidInputError",
    "load",
    "load_gripper",
    "Mesh",
    "min_enclosing_triangle",
    "min_singular_value",
    "MissingDependencyError",
    "MultiBodyError",
    "NoGraspExists",
    "parallel_jaw",
    "parse_cone",
    "PeriodicSpline",
    "PhysicsSettings",
    "CertifiedTolerances",
    "Perturbation",
    "RobustEpsilon",
    "PerturbedGrasps",
    "perturb",
    "certified_tolerances",
    "robust_epsilon",
    "Plan",
    "plan",
    "PlannedGrasp",
    "PolydactylError",
    "Polygon",
    "QualityResult",
    "Reduction",
    "resistance",
    "Retention",
    "retention",
    "SolverError",
    "Sphere",
    "steinitz",
    "Superellipse",
    "Superquadric",
    "SurfaceOfRevolution",
    "tangent_basis",
    "Tolerances",
    "Verification",
    "verify",
    "verify_passive",
    "volume",
    "wrench",
    "wrench_map",
]
