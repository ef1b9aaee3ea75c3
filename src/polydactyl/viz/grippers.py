"""Gripper pose figures: the object, and the gripper's palm and fingers as boxes at the best poses."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._output import save_figure

__all__ = ["plot_gripper_poses", "save_figure"]

_EDGES = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]


def _box_corners(pose: Any, centre: Any, ext: Any) -> Any:
    s = np.array([[i, j, k] for i in (-0.5, 0.5) for j in (-0.5, 0.5) for k in (-0.5, 0.5)])
    local = centre + s * ext
    return local @ pose[:3, :3].T + pose[:3, 3]


def plot_gripper_poses(mesh: Any, poses: Any, gripper: Any, path: str | None = None, *, n: int = 5,
                       max_faces: int = 20000) -> Any:
    """Draw ``mesh`` with the gripper at its ``n`` best poses (palm and fingers as boxes, contacts as dots).

    Parameters
    ----------
    mesh : Mesh
    poses : GripperPoses or list of GripperPose
    gripper : GripperSpec
    path : str, optional
        Write the figure (PNG, SVG, PDF; atomically).
    n : int
    max_faces : int
        Faces beyond this are subsampled for drawing.

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    plist = list(getattr(poses, "poses", poses))[:n]
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    tri = mesh.vertices[mesh.faces]
    if len(tri) > max_faces:
        tri = tri[:: int(np.ceil(len(tri) / max_faces))]
    ax.add_collection3d(Poly3DCollection(tri, facecolor=(0.75, 0.78, 0.85, 0.5),
                                         edgecolor=(0.4, 0.4, 0.5, 0.2), linewidths=0.2))
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(len(plist), 1)))
    pts = [mesh.vertices]
    for p, col in zip(plist, colours, strict=False):
        for _, centre, ext in gripper.boxes(p.opening):
            c = _box_corners(p.pose, centre, ext)
            pts.append(c)
            for a, b in _EDGES:
                ax.plot(*zip(c[a], c[b], strict=True), color=col, linewidth=1.0)
        ax.scatter(*p.contacts.T, color=col, s=20, depthshade=False)
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = (lo + hi) / 2, float((hi - lo).max()) / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"{gripper.name}: best {len(plist)} poses")
    if path is not None:
        save_figure(fig, path)
        plt.close(fig)
    return fig
