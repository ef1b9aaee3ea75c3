"""One-call analysis of a grasp: verdicts, margins, force targets and certificates as a grasp document."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._tol import DEFAULT_TOLERANCES, Tolerances
from .closure import force_closure
from .io import GraspDocument

__all__ = ["analyze_grasp"]


def analyze_grasp(
    doc: GraspDocument,
    *,
    mu: float | None = None,
    cone: str | None = None,
    method: str = "auto",
    tolerances: Tolerances = DEFAULT_TOLERANCES,
) -> dict[str, Any]:
    """Analyse a grasp document and return the grasp JSON of DESIGN.md, filled in.

    Parameters
    ----------
    doc : GraspDocument
        From :func:`polydactyl.io.read_grasp`.
    mu : float, optional
        Overrides the document's friction coefficients (all contacts).
    cone : str, optional
        Overrides the document's cone (``exact``, ``pyramid:M``); ``frictionless`` in a document means
        ``mu = 0``.
    method : str
        Solver, see :func:`polydactyl.force_closure`.
    tolerances : Tolerances

    Returns
    -------
    dict
        ``dimension, object, mu, cone, torque_reference, torque_scale, contacts`` (with ``force``),
        ``equilibrium, force_closure, margin, boundary, rank, certificate`` and ``equilibrium_margin``.
    """
    mu_arr = doc.mu if mu is None else np.full(len(doc.points), float(mu))
    cone_s = cone if cone is not None else doc.cone
    if cone_s in (None, "frictionless"):
        cone_s = "exact"
    model = doc.model
    if model == "frictionless" and np.any(mu_arr > 0):
        model = "hard"
    res = force_closure(
        doc.points, doc.normals, mu_arr, cone=cone_s, model=model,  # type: ignore[arg-type]
        torsion=doc.torsion if model == "soft" else 0.0,
        torque_reference=doc.torque_reference, torque_scale=doc.torque_scale,
        method=method,  # type: ignore[arg-type]
        tolerances=tolerances,
    )
    forces = np.asarray(res.forces)
    contacts = []
    for i in range(len(doc.points)):
        c: dict[str, Any] = {
            "point": doc.points[i].tolist(),
            "normal": doc.normals[i].tolist(),
            "force": float(forces[i]) if forces.ndim == 1 else forces[i].tolist(),
        }
        if res.torsion_moments is not None:
            c["torsion_moment"] = float(np.asarray(res.torsion_moments)[i])
        contacts.append(c)
    out = res.to_dict()
    out.update(object=doc.object, contacts=contacts)
    order = [
        "dimension", "object", "mu", "cone", "model", "torque_reference", "torque_scale", "contacts",
        "equilibrium", "force_closure", "margin", "equilibrium_margin", "boundary", "rank",
        "certificate", "method",
    ]
    return {k: out[k] for k in order if k in out} | {k: v for k, v in out.items() if k not in order}
