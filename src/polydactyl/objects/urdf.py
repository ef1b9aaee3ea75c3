"""URDF input: the collision geometry of a URDF file as one mesh, with its scales and origins.

Parsing is yourdfpy's (a maintained URDF parser); meshes are read by trimesh. Every link's collision
elements (meshes with their ``scale``, and the primitive boxes, cylinders and spheres) are placed by their
``origin`` and by the link's pose at the zero joint configuration, and concatenated in the base link's frame.
``package://`` and relative file names are resolved against the URDF's folder (pybullet's convention). The
result goes through :meth:`polydactyl.objects.Mesh.create` like any mesh: several pieces become their union.
"""

from __future__ import annotations

import functools
import io
import logging
import os
import re
from pathlib import Path

import numpy as np

from .._typing import FloatArray, IntArray
from ..errors import InvalidInputError

__all__ = ["URDF_EXTENSIONS", "lenient_urdf", "read_urdf_arrays"]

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


# attributes whose values are numbers (URDF's origin, geometry, limits, inertia and dynamics)
_NUMERIC = frozenset({"xyz", "rpy", "size", "scale", "radius", "length", "lower", "upper", "effort",
                      "velocity", "value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "damping", "friction",
                      "multiplier", "offset", "soft_lower_limit", "soft_upper_limit", "k_position",
                      "k_velocity"})
_ATTRIBUTE = re.compile(r'(\b[A-Za-z_][\w:.-]*)\s*=\s*"([^"]*)"')
_OPTENV = re.compile(r"\$\(optenv\s+(\S+)((?:\s+[^)\s]+)*)\s*\)")


def lenient_urdf(text: str) -> tuple[str, list[str]]:
    """URDF text with the slips strict parsers refuse fixed, and what was changed.

    Fixes, as pybullet's own reader tolerates them: numbers with a stray trailing ``,`` ``.`` or ``;``
    (``xyz="0.07, 0, -0.69"``, ``lower="-1.57."``), xacro's ``$(optenv NAME default)`` left unexpanded
    (replaced by its default; the environment is not read, so the result does not depend on it), and
    pybullet's ``spherical`` joints (read as fixed: the geometry is placed at the zero configuration).
    """
    changes: list[str] = []

    def optenv(m: re.Match[str]) -> str:
        default = m.group(2).strip()
        changes.append(f"$(optenv {m.group(1)} ...) read as its default {default!r}")
        return default

    def attribute(m: re.Match[str]) -> str:
        name, value = m.group(1), m.group(2)
        if name == "type" and value in ("spherical",):
            # pybullet's ball joint, unknown to URDF parsers: at the zero configuration read here it places
            # its child exactly as a fixed joint does
            changes.append(f'type="{value}" joint read as fixed (the zero configuration)')
            return m.group(0).replace(f'"{value}"', '"fixed"')
        value2 = _OPTENV.sub(optenv, value)
        if name in _NUMERIC:
            tokens = value2.split()
            fixed = []
            for t in tokens:
                try:
                    float(t)
                    fixed.append(t)
                    continue
                except ValueError:
                    pass
                t2 = t.rstrip(",.;")
                try:
                    float(t2)
                except ValueError:
                    fixed.append(t)  # not a slip: leave it for the parser to report
                    continue
                changes.append(f"{name}={value!r}: {t!r} read as {t2}")
                fixed.append(t2)
            value2 = " ".join(fixed)
        return m.group(0) if value2 == value else f'{name}="{value2}"'

    out = _ATTRIBUTE.sub(attribute, text)
    counts: dict[str, int] = {}
    for c in changes:
        counts[c] = counts.get(c, 0) + 1
    return out, [c if n == 1 else f"{c} (x{n})" for c, n in counts.items()]


def _rpy_matrix(rpy: FloatArray) -> FloatArray:
    """URDF's fixed-axis roll, pitch, yaw: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    r, p, y = (float(x) for x in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def capsules_as_primitives(text: str) -> tuple[str, int]:
    """URDF text with pybullet's ``<capsule radius length>`` collisions as a cylinder and two spheres.

    A capsule is the union of its cylinder (``length`` between the sphere centres, along the collision
    frame's z axis) and the spheres at its ends, so this is the same solid in shapes URDF parsers know
    (the union is taken when the mesh is built). Returns the text and the number of capsules replaced.
    """
    from lxml import etree as ET  # type: ignore[import-untyped]  # yourdfpy's XML library

    root = ET.fromstring(text.encode("utf-8"), ET.XMLParser(recover=True, remove_comments=True))
    count = 0
    for link in root.iter("link"):
        for col in list(link.findall("collision")):
            geo = col.find("geometry")
            cap = geo.find("capsule") if geo is not None else None
            if cap is None:
                continue
            r = float(cap.get("radius", "0"))
            L = float(cap.get("length", "0"))
            org = col.find("origin")
            xyz, rpy = (np.array([float(x) for x in ((org.get(key) if org is not None else None) or "0 0 0")
                                  .split()]) for key in ("xyz", "rpy"))
            axis = _rpy_matrix(rpy)[:, 2]
            index = list(link).index(col)
            link.remove(col)
            parts = [("cylinder", xyz, {"radius": repr(r), "length": repr(L)}),
                     ("sphere", xyz + 0.5 * L * axis, {"radius": repr(r)}),
                     ("sphere", xyz - 0.5 * L * axis, {"radius": repr(r)})]
            for k, (shape, at, attrs) in enumerate(parts):
                new = ET.Element("collision", {"name": f"{col.get('name', 'capsule')}_{shape}{k}"})
                ET.SubElement(new, "origin", {"xyz": " ".join(repr(float(x)) for x in at),
                                              "rpy": " ".join(repr(float(x)) for x in rpy)})
                ET.SubElement(ET.SubElement(new, "geometry"), shape, attrs)
                link.insert(index + k, new)
            count += 1
    return str(ET.tostring(root, encoding="unicode")), count


def read_urdf_arrays(path: str | os.PathLike[str], *, lenient: bool = False,
                     notes: list[str] | None = None) -> tuple[FloatArray, IntArray]:
    """Vertices and faces of a URDF's collision geometry (no validation).

    With ``lenient``, a file the strict parser refuses is read again with :func:`lenient_urdf`'s fixes,
    each listed in ``notes``.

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

    def parse(src: str | io.BytesIO) -> yourdfpy.URDF:
        return yourdfpy.URDF.load(src, build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=True, load_collision_meshes=True,
                                  filename_handler=handler)

    raw = p.read_bytes()
    try:
        try:
            if b"<capsule" in raw:
                # pybullet's capsules, which yourdfpy does not know, as the cylinder and spheres they unite
                text0, _ = capsules_as_primitives(raw.decode("utf-8", errors="replace"))
                u = parse(io.BytesIO(text0.encode("utf-8")))
            else:
                u = parse(str(p))
        except Exception as exc:  # yourdfpy and lxml raise many types for malformed files
            first = InvalidInputError(f"{p}: could not read the URDF ({type(exc).__name__}: {exc})")
            if not lenient:
                raise first from None
            text, changes = lenient_urdf(raw.decode("utf-8", errors="replace"))
            if not changes:
                raise first from None
            try:
                if "<capsule" in text:
                    text, _ = capsules_as_primitives(text)
                u = parse(io.BytesIO(text.encode("utf-8")))
            except Exception as exc2:  # noqa: BLE001 - as above
                raise InvalidInputError(
                    f"{first}; read leniently ({'; '.join(changes)}) it still fails "
                    f"({type(exc2).__name__}: {exc2})") from None
            if notes is not None:
                notes.append("read the URDF leniently, as pybullet does: " + "; ".join(changes))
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
