"""URDF input: the collision geometry of a URDF file as one mesh, with its scales and origins.

Parsing is yourdfpy's (a maintained URDF parser); meshes are read by trimesh. Every link's collision
elements (meshes with their ``scale``, and the primitive boxes, cylinders and spheres) are placed by their
``origin`` and by the link's pose at the zero joint configuration, and concatenated in the base link's frame.
``package://`` and relative file names are resolved against the URDF's folder (pybullet's convention). The
result goes through :meth:`polydactyl.objects.Mesh.create` like any mesh: several pieces become their union.
"""

from __future__ import annotations

import functools
import logging
import os
from pathlib import Path

import numpy as np

from .._typing import FloatArray, IntArray
from ..errors import InvalidInputError

__all__ = ["URDF_EXTENSIONS", "read_urdf_arrays"]

URDF_EXTENSIONS = (".urdf",)


def _resolve(fname: str, root: Path) -> str:
    """A URDF's mesh file name as a path: ``package://pkg/rest`` or relative, against the URDF's folder.

    pybullet's convention: ``package://`` names resolve beside the URDF, with or without the package
    folder, or in a parent folder named like the package.
    """
    name = fname[len("package://"):] if fname.startswith("package://") else fname
    if name.startswith("file://"):
        name = name[len("file://"):]
    if os.path.isabs(name):
        return name
    parts = Path(name).parts
    tries = [root / name]
    if len(parts) > 1:
        tries.append(root / Path(*parts[1:]))
        for up in root.parents:
            if up.name == parts[0]:
                tries.append(up / Path(*parts[1:]))
            tries.append(up / name)
    for t in tries:
        if t.is_file():
            return str(t)
    return str(tries[0])


def read_urdf_arrays(path: str | os.PathLike[str]) -> tuple[FloatArray, IntArray]:
    """Vertices and faces of a URDF's collision geometry (no validation).

    Raises
    ------
    InvalidInputError
        Missing or unreadable file, a mesh file it names that cannot be found, or no collision geometry.
    """
    import yourdfpy

    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file")
    handler = functools.partial(_resolve, root=p.parent)
    log = logging.getLogger("yourdfpy")
    level = log.level
    log.setLevel(logging.CRITICAL)  # it logs each parsing fallback; failures are reported below instead
    try:
        u = yourdfpy.URDF.load(str(p), build_scene_graph=False, load_meshes=False,
                               build_collision_scene_graph=True, load_collision_meshes=True,
                               filename_handler=handler)
    except Exception as exc:  # yourdfpy and lxml raise many types for malformed files
        raise InvalidInputError(f"{p}: could not read the URDF ({type(exc).__name__}: {exc})") from None
    finally:
        log.setLevel(level)
    for link in u.robot.links:
        for c in link.collisions:
            g = c.geometry
            if g is not None and g.mesh is not None and not os.path.isfile(handler(g.mesh.filename)):
                raise InvalidInputError(
                    f"{p}: collision mesh {g.mesh.filename!r} of link {link.name!r} not found (looked beside "
                    "the URDF and in its parent folders)"
                )
    scene = u.collision_scene
    if scene is None or not len(scene.geometry):
        raise InvalidInputError(f"{p}: the URDF has no collision geometry")
    mesh = scene.to_geometry()
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if len(f) == 0:
        raise InvalidInputError(f"{p}: the URDF's collision geometry holds no triangle faces")
    return v, f
