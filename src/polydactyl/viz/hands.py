"""Hand grasp figures: the object, the hand's meshes in the grasp, the contacts made and their cones."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._output import save_figure

__all__ = ["hand_grasp_triangles", "plot_hand_grasp", "save_figure"]


def hand_grasp_triangles(hand: Any, grasp: Any) -> list[tuple[str, Any, Any]]:
    """The hand's surface in a grasp (a :class:`~polydactyl.hands.HandGrasp` or its JSON dict)."""
    if isinstance(grasp, dict):
        q = np.array([grasp["joints"][n] for n in hand.joint_names]) if isinstance(grasp["joints"], dict) \
            else np.asarray(grasp["joints"], dtype=np.float64)
        T = np.asarray(grasp["palm_pose"], dtype=np.float64)
    else:
        q, T = grasp.q, grasp.palm_pose
    return hand.triangles(q, T)


def _cone_lines(P: Any, N: Any, mu: float, length: float, sides: int = 8) -> list[Any]:
    """Edges of each contact's friction cone (outside the object: the fingertip's side)."""
    out = []
    for p, n in zip(np.asarray(P), np.asarray(N), strict=True):
        h = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(n, h)
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        for a in np.linspace(0, 2 * math.pi, sides, endpoint=False):
            e = -(n + mu * (math.cos(a) * u + math.sin(a) * v))
            out.append(np.stack([p, p + length * e / np.linalg.norm(e)]))
    return out


def plot_hand_grasp(mesh: Any, result: Any, path: str | None = None, *, index: int = 0,
                    max_faces: int = 20000) -> Any:
    """Draw ``mesh`` with the hand in one grasp of a :func:`~polydactyl.hands.hand_grasps` result.

    The hand's visual meshes (translucent), the contacts made (red dots) and their friction cones (the
    fingertips' side), with the object.

    Parameters
    ----------
    mesh : Mesh
    result : HandGrasps
    path : str, optional
        Write the figure (PNG, SVG, PDF; atomically).
    index : int
        Which grasp (0: the best epsilon).
    max_faces : int
        Faces beyond this (object and hand each) are subsampled for drawing.

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    g = result[index]
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)]
    if len(tri) > max_faces:
        tri = tri[:: int(np.ceil(len(tri) / max_faces))]
    ax.add_collection3d(Poly3DCollection(tri, facecolor=(0.55, 0.62, 0.8, 0.45),
                                         edgecolor=(0.3, 0.3, 0.45, 0.3), linewidths=0.2))
    hand_tri = [V[F] for _, V, F in hand_grasp_triangles(result.hand, g)]
    H = np.concatenate(hand_tri) if hand_tri else np.zeros((0, 3, 3))
    if len(H) > max_faces:
        H = H[:: int(np.ceil(len(H) / max_faces))]
    ax.add_collection3d(Poly3DCollection(H, facecolor=(0.93, 0.62, 0.35, 0.55),
                                         edgecolor=(0.55, 0.35, 0.15, 0.15), linewidths=0.1))
    size = float(mesh.largest_radius)
    ax.scatter(*g.points.T, color="crimson", s=25, depthshade=False, label="contacts made")
    ax.add_collection3d(Line3DCollection(_cone_lines(g.points, g.normals, result.mu, 0.35 * size),
                                         colors="crimson", linewidths=0.6, alpha=0.7))
    pts = np.concatenate([np.asarray(mesh.vertices), g.points, H.reshape(-1, 3)])
    c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    r = 0.55 * float(np.ptp(pts, axis=0).max())
    ax.set(xlim=(c[0] - r, c[0] + r), ylim=(c[1] - r, c[1] + r), zlim=(c[2] - r, c[2] + r))
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(f"{result.hand.name} on {result.object}: grasp {index + 1} of {len(result)}, "
                 f"epsilon {g.epsilon:.3g}", fontsize=9)
    ax.legend(loc="upper left", fontsize=8)
    if path is not None:
        save_figure(fig, path)
        plt.close(fig)
    return fig
