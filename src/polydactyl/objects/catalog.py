"""Built-in shapes by spec string, and :func:`load` for spec strings and files alike.

Spec strings are ``name`` or ``name:arg,arg,...`` (DESIGN.md): boxes and rectangles take full side lengths;
ellipses, superellipses and ellipsoids semi-axes; ``cylinder:r,h`` radius and height; ``sphere``, ``disc``
and ``cube`` are unit (radius 1, side 1) unless sized.
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._tol import DEFAULT_TOLERANCES, Tolerances
from ..errors import InvalidInputError
from .base import MESH_EXTENSIONS

if TYPE_CHECKING:
    from .mesh import Mesh
    from .polygon import Polygon

__all__ = ["SHAPES", "UNITS", "ShapeSpec", "load", "parse_spec"]

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254}
"""Length units an object's coordinates may be declared in, as metres per unit."""

GraspObj = Any  # Polygon | Mesh | Curve | Surface


@dataclass(frozen=True)
class ShapeSpec:
    """One built-in shape: its arguments, defaults and builder."""

    name: str
    args: tuple[str, ...]
    defaults: tuple[float, ...]
    dimension: int
    kind: str
    summary: str
    build: Callable[..., GraspObj]
    integer_args: tuple[str, ...] = ()

    @property
    def usage(self) -> str:
        """``name[:a,b,...]`` with the defaults."""
        if not self.args:
            return self.name
        req = len(self.args) - len(self.defaults)
        parts = [a if i < req else f"{a}={self.defaults[i - req]:g}" for i, a in enumerate(self.args)]
        return f"{self.name}:{','.join(parts)}"


def _tm_mesh(tm: Any, name: str, exceptional: bool | None = None) -> Mesh:
    from .mesh import Mesh

    return Mesh.create(np.asarray(tm.vertices), np.asarray(tm.faces), name=name,
                       analytic_exceptional=exceptional)


def _box(name: str, x: float, y: float, z: float) -> Mesh:
    import trimesh

    return _tm_mesh(trimesh.creation.box(extents=(x, y, z)), name, False)


def _tetra(name: str, s: float) -> Mesh:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float) * (s / (2 * np.sqrt(2)))
    f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    from .mesh import Mesh

    return Mesh.create(v, f, name=name, analytic_exceptional=False)


def _octa(name: str, r: float) -> Mesh:
    import trimesh

    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]]) * r
    tm = trimesh.convex.convex_hull(v)
    return _tm_mesh(tm, name, False)


def _icosa(name: str, r: float) -> Mesh:
    import trimesh

    tm = trimesh.creation.icosahedron()
    tm.apply_scale(r / float(np.linalg.norm(tm.vertices, axis=1).max()))
    return _tm_mesh(tm, name, False)


def _icosphere(name: str, sub: float, r: float) -> Mesh:
    import trimesh

    if sub > 7:
        raise InvalidInputError(f"{name}: at most 7 subdivisions (that is already 327,680 faces)")
    return _tm_mesh(trimesh.creation.icosphere(subdivisions=int(sub), radius=r), name, False)


def _cylinder(name: str, r: float, h: float) -> Mesh:
    import trimesh

    # a surface of revolution: exceptional, although its 64-gon mesh is (barely) not
    return _tm_mesh(trimesh.creation.cylinder(radius=r, height=h, sections=64), name, True)


def _rect(name: str, w: float, h: float) -> Polygon:
    from .polygon import Polygon

    return Polygon.create([[w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2], [-w / 2, -h / 2]], name=name)


def _smooth(cls: str, *args: Any, **kwargs: Any) -> Any:
    """Build the smooth shape ``cls`` (imported here: scipy.interpolate is slow to import)."""
    from . import smooth

    return getattr(smooth, cls)(*args, **kwargs)


MAX_SIDES = 100_000
"""The most sides of a ``regular-polygon`` spec (more is unbounded work: 1e8 sides took 40 s and 16 GB)."""


def _regular(name: str, k: float, r: float) -> Polygon:
    from .polygon import regular_polygon

    if k > MAX_SIDES:
        raise InvalidInputError(f"{name}: at most {MAX_SIDES:,} sides (a polygon that fine is a circle to "
                                "rounding; use disc:R for the smooth circle)")
    return regular_polygon(int(k), r, name=name)


SHAPES: dict[str, ShapeSpec] = {
    s.name: s
    for s in [
        ShapeSpec("box", ("x", "y", "z"), (), 3, "mesh", "box with full side lengths x, y, z",
                  lambda n, x, y, z: _box(n, x, y, z)),
        ShapeSpec("cube", ("side",), (1.0,), 3, "mesh", "cube with side length",
                  lambda n, s: _box(n, s, s, s)),
        ShapeSpec("tetrahedron", ("edge",), (1.0,), 3, "mesh", "regular tetrahedron with edge length",
                  lambda n, s: _tetra(n, s)),
        ShapeSpec("octahedron", ("radius",), (1.0,), 3, "mesh", "regular octahedron, vertices at radius",
                  lambda n, r: _octa(n, r)),
        ShapeSpec("icosahedron", ("radius",), (1.0,), 3, "mesh",
                  "regular icosahedron (20 facets), vertices at radius", lambda n, r: _icosa(n, r)),
        ShapeSpec("icosphere", ("subdivisions", "radius"), (2.0, 1.0), 3, "mesh",
                  "subdivided icosahedron approximating a sphere", _icosphere, ("subdivisions",)),
        ShapeSpec("cylinder", ("r", "h"), (1.0, 2.0), 3, "mesh",
                  "cylinder of radius r and height h (64-gon mesh; exceptional)", _cylinder),
        ShapeSpec("sphere", ("radius",), (1.0,), 3, "surface", "sphere (exceptional)",
                  lambda n, r: _smooth("Sphere", r, name=n)),
        ShapeSpec("ellipsoid", ("a", "b", "c"), (), 3, "surface", "ellipsoid with semi-axes a, b, c",
                  lambda n, a, b, c: _smooth("Ellipsoid", a, b, c, name=n)),
        ShapeSpec("superquadric", ("a", "b", "c", "e1", "e2"), (0.5, 0.5), 3, "surface",
                  "superellipsoid with semi-axes a, b, c and exponents e1, e2 in (0, 1]",
                  lambda n, a, b, c, e1, e2: _smooth("Superquadric", a, b, c, e1, e2, name=n)),
        ShapeSpec("regular-polygon", ("sides", "radius"), (1.0,), 2, "polygon",
                  "regular polygon with circumradius", _regular,
                  ("sides",)),
        ShapeSpec("rectangle", ("w", "h"), (), 2, "polygon", "rectangle with full side lengths w, h",
                  lambda n, w, h: _rect(n, w, h)),
        ShapeSpec("square", ("side",), (1.0,), 2, "polygon", "square with side length",
                  lambda n, s: _rect(n, s, s)),
        ShapeSpec("disc", ("radius",), (1.0,), 2, "curve", "circle (exceptional)",
                  lambda n, r: _smooth("Ellipse", r, r, name=n)),
        ShapeSpec("ellipse", ("a", "b"), (), 2, "curve", "ellipse with semi-axes a, b",
                  lambda n, a, b: _smooth("Ellipse", a, b, name=n)),
        ShapeSpec("superellipse", ("a", "b", "n"), (4.0,), 2, "curve",
                  "|x/a|^n + |y/b|^n = 1 with semi-axes a, b and n >= 2",
                  lambda nm, a, b, n: _smooth("Superellipse", a, b, n, name=nm)),
    ]
}


def parse_spec(spec: str) -> tuple[ShapeSpec, tuple[float, ...]]:
    """Split and check a spec string; return the shape and its full argument tuple.

    Raises
    ------
    InvalidInputError
        Unknown name (with suggestions), wrong arity, non-numeric, non-finite or non-positive sizes.
    """
    text = spec.strip()
    name, _, rest = text.partition(":")
    name = name.strip().lower()
    if name not in SHAPES:
        close = difflib.get_close_matches(name, list(SHAPES), n=2)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        raise InvalidInputError(
            f"unknown shape {spec!r}{hint} (not a file either); `polydactyl shapes` lists the built-ins"
        )
    sh = SHAPES[name]
    parts = [p.strip() for p in rest.split(",")] if rest.strip() else []
    req = len(sh.args) - len(sh.defaults)
    if not req <= len(parts) <= len(sh.args):
        need = f"{req}" if req == len(sh.args) else f"{req} to {len(sh.args)}"
        raise InvalidInputError(
            f"shape {spec!r}: {name} takes {need} argument(s) ({sh.usage}), got {len(parts)}"
        )
    vals: list[float] = []
    for a, p in zip(sh.args, parts, strict=False):
        try:
            x = float(p)
        except ValueError:
            raise InvalidInputError(f"shape {spec!r}: {a}={p!r} is not a number") from None
        if not np.isfinite(x) or x <= 0:
            raise InvalidInputError(f"shape {spec!r}: {a} must be a positive finite number, got {p}")
        if a in sh.integer_args and x != int(x):
            raise InvalidInputError(f"shape {spec!r}: {a} must be an integer, got {p}")
        vals.append(x)
    vals += list(sh.defaults[len(vals) - req:]) if len(vals) >= req else []
    return sh, tuple(vals)


def _from_json(path: Path, clean: bool, tol: Tolerances) -> GraspObj:
    from ..io import read_json
    from .polygon import Polygon
    from .smooth import (
        Ellipse,
        Ellipsoid,
        FourierCurve,
        PeriodicSpline,
        Sphere,
        Superellipse,
        Superquadric,
        SurfaceOfRevolution,
    )

    data = read_json(path, "an object .json document (polygon vertices or a shape)")
    name = str(path)
    if isinstance(data, dict) and "contacts" in data and "vertices" not in data:
        raise InvalidInputError(
            f"{path}: this is a grasp document, not an object; use `polydactyl analyze OBJECT --grasp {path}`"
        )
    if isinstance(data, dict) and "vertices" in data:
        return Polygon.create(data["vertices"], name=name, clean=clean, tolerances=tol)
    if isinstance(data, dict) and "type" in data:
        t = str(data["type"]).lower()
        try:
            if t == "ellipse":
                return Ellipse(float(data["a"]), float(data["b"]), name=name)
            if t == "superellipse":
                return Superellipse(float(data["a"]), float(data["b"]), float(data.get("n", 4)), name=name)
            if t == "fourier":
                return FourierCurve(data["cos"], data["sin"], data.get("center", [0, 0]), name=name)
            if t == "spline":
                return PeriodicSpline(data["points"], name=name)
            if t == "ellipsoid":
                return Ellipsoid(float(data["a"]), float(data["b"]), float(data["c"]), name=name)
            if t == "sphere":
                return Sphere(float(data.get("radius", 1.0)), name=name)
            if t == "superquadric":
                return Superquadric(*(float(data[k]) for k in ("a", "b", "c", "e1", "e2")), name=name)
            if t == "revolution":
                return SurfaceOfRevolution(data["profile"], name=name)
        except KeyError as exc:
            raise InvalidInputError(f"{path}: a {t!r} shape needs the key {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{path}: malformed {t!r} shape ({exc})") from None
        raise InvalidInputError(
            f"{path}: unknown shape type {t!r}; use ellipse, superellipse, fourier, spline, ellipsoid, "
            "sphere, superquadric or revolution"
        )
    raise InvalidInputError(
        f"{path}: expected a polygon {{\"vertices\": [[x, y], ...]}} or a smooth shape {{\"type\": ...}}"
    )


def load(
    spec_or_path: str | os.PathLike[str],
    *,
    repair: bool = False,
    body: int | str | None = None,
    clean: bool = False,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    check_self_intersection: bool | None = None,
    units: str | None = None,
    scale: float | None = None,
) -> GraspObj:
    """Load an object from a spec string (``box:2,1,0.5``) or a file.

    Parameters
    ----------
    spec_or_path : str, path-like, object, trimesh.Trimesh or (vertices, faces)
        A built-in spec (``polydactyl shapes``), a mesh file (``.stl .obj .ply .off .glb``), a ``.urdf``
        (its collision geometry, scaled and placed; see :mod:`polydactyl.objects.urdf`) or a ``.json``
        polygon or smooth shape. Also, already in memory: a polydactyl object (returned as it is), a
        ``trimesh.Trimesh`` or ``trimesh.Scene`` (its geometry in world coordinates), a ``(vertices, faces)``
        pair (a mesh, as :meth:`Mesh.create`) or an ``(n, 2)`` array of polygon vertices.
    repair : bool
        Meshes: repair instead of raising (see :meth:`polydactyl.objects.Mesh.create`).
    body : int, "largest", "union" or None
        Meshes with several bodies (default: their union; see :meth:`polydactyl.objects.Mesh.create`).
    clean : bool
        Polygons: drop repeated and collinear vertices instead of raising.
    tolerances : Tolerances
    check_self_intersection : bool or None
        Meshes: look for intersecting faces (default: meshes of up to 200,000 faces).
    units : {"m", "cm", "mm", "in"}, optional
        The unit of the input's coordinates (a mesh file's or a spec string's numbers); the object is
        converted to metres and records ``units="m"``. A URDF is in metres by definition (its mesh scale is
        applied), so it takes no other unit. Undeclared (the default), a mesh keeps its file's numbers and
        records ``units=None``.
    scale : float, optional
        A further factor ``> 0`` on the coordinates (after ``units``), recorded in ``scale``.

    Returns
    -------
    Polygon, Mesh, Curve or Surface

    Raises
    ------
    InvalidInputError
        Missing files, unknown extensions or shapes, malformed JSON, bad spec arguments.
    DegenerateGeometryError
        Invalid geometry (open meshes, self-intersecting polygons, ...).
    """
    if units is not None or scale is not None:
        o = load(spec_or_path, repair=repair, body=body, clean=clean, tolerances=tolerances,
                 check_self_intersection=check_self_intersection)
        return with_units(o, units, scale)
    if not isinstance(spec_or_path, (str, os.PathLike)):
        return _from_object(spec_or_path, repair=repair, body=body, clean=clean, tolerances=tolerances,
                            check_self_intersection=check_self_intersection)
    if isinstance(spec_or_path, os.PathLike):
        path: Path | None = Path(spec_or_path)
    else:
        if not spec_or_path.strip():
            raise InvalidInputError("an object must be a spec string or a path, got an empty string")
        looks_like_file = Path(spec_or_path).suffix.lower() in (*MESH_EXTENSIONS, ".json", ".urdf") or (
            os.sep in spec_or_path
        )
        path = Path(spec_or_path) if looks_like_file or Path(spec_or_path).is_file() else None
    if path is not None:
        ext = path.suffix.lower()
        if ext == ".json":
            if not path.is_file():
                raise InvalidInputError(f"{path}: no such file")
            return _from_json(path, clean, tolerances)
        if ext in MESH_EXTENSIONS or ext == ".urdf":
            from .mesh import load_mesh

            m = load_mesh(path, repair=repair, body=body, tolerances=tolerances,
                          check_self_intersection=check_self_intersection)
            if ext == ".urdf":
                import dataclasses

                m = dataclasses.replace(m, units="m")
            return m
        if path.exists():
            raise InvalidInputError(
                f"{path}: unknown file type {ext or '(none)'}; use {', '.join(MESH_EXTENSIONS)}, .urdf or "
                ".json"
            )
        raise InvalidInputError(f"{path}: no such file")
    sh, vals = parse_spec(str(spec_or_path))
    return sh.build(str(spec_or_path).strip(), *vals)


def with_units(o: GraspObj, units: str | None, scale: float | None) -> GraspObj:
    """``o`` with its coordinates declared in ``units`` (converted to metres) and multiplied by ``scale``.

    Raises
    ------
    InvalidInputError
        An unknown unit, a scale that is not a finite number ``> 0``, another unit than metres for a URDF,
        or a smooth shape (give its sizes in its spec instead: ``ellipse:0.02,0.01``).
    """
    import dataclasses

    from .._validate import real_scalar

    if units is not None and units not in UNITS:
        raise InvalidInputError(f"units must be one of {', '.join(UNITS)}, got {units!r}")
    s = 1.0 if scale is None else real_scalar(scale, "scale", lo=0.0, lo_open=True, hi=1e12)
    name = getattr(o, "name", "the object")
    current = getattr(o, "units", None)
    if current == "m" and units not in (None, "m") and str(name).lower().endswith(".urdf"):
        raise InvalidInputError(f"{name}: a URDF is in metres by definition (its mesh scale is applied); "
                                "use scale to resize it")
    f = (1.0 if units is None or current == "m" else UNITS[units]) * s
    if not hasattr(o, "vertices") or not dataclasses.is_dataclass(o):
        if f != 1.0 or units not in (None, "m"):
            raise InvalidInputError(f"{name} is a smooth shape: units and scale apply to meshes and "
                                    "polygons; give a smooth shape's sizes in its spec (e.g. "
                                    "ellipse:0.02,0.01)")
        return o
    obj: Any = o
    v = np.asarray(obj.vertices, dtype=np.float64) * f
    if not np.all(np.isfinite(v)):
        raise InvalidInputError(f"{name}: scaled by {f:g}, its coordinates overflow; use a smaller scale")
    declared = "m" if (units is not None or current == "m") else None
    out: GraspObj = dataclasses.replace(obj, vertices=v, units=declared, scale=float(obj.scale) * f)
    if getattr(obj, "_convex_pieces", None) is not None:
        from .mesh import _carry_pieces

        _carry_pieces(obj, out, f)
    return out


def _from_object(obj: Any, *, repair: bool, body: int | str | None, clean: bool, tolerances: Tolerances,
                 check_self_intersection: bool | None) -> GraspObj:
    """An in-memory object: polydactyl's own, a trimesh mesh or scene, (vertices, faces), polygon vertices."""
    from .mesh import Mesh
    from .polygon import Polygon
    from .smooth import Curve, Surface

    if isinstance(obj, (Polygon, Mesh, Curve, Surface)):
        return obj
    mesh_kw: dict[str, Any] = {"repair": repair, "body": body, "tolerances": tolerances,
               "check_self_intersection": check_self_intersection}
    mod = type(obj).__module__ or ""
    if mod.startswith("trimesh"):
        import trimesh

        if isinstance(obj, trimesh.Scene):
            obj = obj.to_geometry() if hasattr(obj, "to_geometry") else obj.dump(concatenate=True)
        if not isinstance(obj, trimesh.Trimesh):
            raise InvalidInputError(f"a trimesh {type(obj).__name__} has no triangles to grasp; give a "
                                    "Trimesh or a Scene of them")
        name = str(obj.metadata.get("file_name") or obj.metadata.get("name") or "trimesh")
        return Mesh.create(np.asarray(obj.vertices), np.asarray(obj.faces), name=name, **mesh_kw)
    if isinstance(obj, tuple) and len(obj) == 2:
        return Mesh.create(obj[0], obj[1], **mesh_kw)
    if isinstance(obj, (np.ndarray, list)):
        a = np.asarray(obj) if isinstance(obj, np.ndarray) else None
        if a is not None and a.ndim == 2 and a.shape[1] == 2:
            return Polygon.create(a, clean=clean, tolerances=tolerances)
    raise InvalidInputError(
        f"an object must be a spec string (see `polydactyl shapes`), a file path, a polydactyl object, a "
        f"trimesh.Trimesh, a (vertices, faces) pair or (n, 2) polygon vertices; got {type(obj).__name__}")
