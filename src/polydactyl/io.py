"""Reading and writing grasp documents (the JSON of DESIGN.md), atomically.

A grasp document::

    {"dimension": 3, "object": "box:2,1,0.5", "mu": 0.0, "cone": "frictionless",
     "torque_reference": [0, 0, 0], "torque_scale": 1.1456,
     "contacts": [{"point": [1.0, 0.2, 0.1], "normal": [-1.0, 0.0, 0.0], "force": 0.13}], ...}

Only ``contacts`` (each with ``point`` and ``normal``) is required for reading. ``mu`` may be a number or be
given per contact (``"mu"`` inside a contact); ``model`` and ``torsion`` (soft contacts) are optional.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._typing import FloatArray
from .errors import InvalidInputError

__all__ = ["GRASP_DOCUMENT_KINDS", "GraspDocument", "atomic_write_text", "grasp_documents", "read_grasp",
           "read_grasp_dicts", "read_grasps", "read_json", "read_points", "write_json"]


@dataclass(frozen=True)
class GraspDocument:
    """A grasp read from JSON.

    Attributes
    ----------
    points : (k, d) float
    normals : (k, d) float
    mu : (k,) float
    cone : str or None
        As written in the file (``"frictionless"`` is read as no friction).
    model : str or None
    torsion : (k,) float
    torque_reference : (d,) float or None
    torque_scale : float or None
    object : str or None
    source : str
        Where it was read from.
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    cone: str | None
    model: str | None
    torsion: FloatArray
    torque_reference: FloatArray | None
    torque_scale: float | None
    object: str | None
    source: str


def _vec(doc: str, where: str, v: Any, d: int | None) -> list[float]:
    if not isinstance(v, list) or not all(
        isinstance(x, (int, float)) and not isinstance(x, bool) for x in v
    ):
        raise InvalidInputError(f"{doc}: {where} must be a list of numbers, got {v!r}")
    if d is not None and len(v) != d:
        raise InvalidInputError(f"{doc}: {where} has {len(v)} coordinates, expected {d}")
    if not all(math.isfinite(x) for x in v):
        raise InvalidInputError(f"{doc}: {where} contains NaN or infinity ({v}); fix or drop the contact")
    return [float(x) for x in v]


def _friction(doc: str, where: str, v: Any) -> float:
    """A friction coefficient or torsion length: a finite number >= 0 (the one check every reader uses)."""
    from ._validate import real_scalar

    return real_scalar(v, f"{doc}: {where}", lo=0.0)


def parse_grasp(data: Any, source: str = "<grasp>", *, normals_optional: bool = False) -> GraspDocument:
    """Validate a decoded grasp document.

    Parameters
    ----------
    data : dict
        The decoded JSON.
    source : str
        Name used in error messages.

    Returns
    -------
    GraspDocument

    Raises
    ------
    InvalidInputError
        Naming the file and what is missing or malformed.
    """
    if not isinstance(data, dict):
        raise InvalidInputError(f"{source}: a grasp document must be a JSON object")
    contacts = data.get("contacts")
    if not isinstance(contacts, list) or not contacts:
        raise InvalidInputError(
            f"{source}: needs a non-empty 'contacts' list of {{'point': [...], 'normal': [...]}}"
        )
    dim = data.get("dimension")
    if dim is not None and dim not in (2, 3):
        raise InvalidInputError(f"{source}: 'dimension' must be 2 or 3, got {dim!r}")
    pts, nrm, mus, tors = [], [], [], []
    mu0 = data.get("mu", 0.0)
    if isinstance(mu0, list):
        if len(mu0) != len(contacts):
            raise InvalidInputError(
                f"{source}: 'mu' has {len(mu0)} values for {len(contacts)} contacts"
            )
    elif not isinstance(mu0, (int, float)) or isinstance(mu0, bool):
        raise InvalidInputError(f"{source}: 'mu' must be a number or a list, got {mu0!r}")
    for i, c in enumerate(contacts):
        if not isinstance(c, dict) or "point" not in c or ("normal" not in c and not normals_optional):
            raise InvalidInputError(f"{source}: contact {i} needs 'point' and 'normal'")
        p = _vec(source, f"contact {i} point", c["point"], dim)
        d = dim if dim is not None else len(p)
        pts.append(p)
        nrm.append(_vec(source, f"contact {i} normal", c["normal"], d) if "normal" in c else [math.nan] * d)
        if "normal" in c and not any(nrm[-1]):
            raise InvalidInputError(f"{source}: contact {i} normal is the zero vector; give the inward "
                                    "normal")
        m = c.get("mu", mu0[i] if isinstance(mu0, list) else mu0)
        mus.append(_friction(source, f"contact {i} mu", m))
        tors.append(_friction(source, f"contact {i} torsion", c.get("torsion", data.get("torsion", 0.0))))
    if len({len(p) for p in pts}) != 1 or len(pts[0]) not in (2, 3):
        raise InvalidInputError(
            f"{source}: every contact point must have 2 or 3 coordinates, all the same"
        )
    ref = data.get("torque_reference")
    ref_a = None if ref is None else np.array(_vec(source, "torque_reference", ref, len(pts[0])))
    scale = data.get("torque_scale")
    if scale is not None and (not isinstance(scale, (int, float)) or not scale > 0):
        raise InvalidInputError(f"{source}: 'torque_scale' must be a positive number")
    cone = data.get("cone")
    if cone is not None and not isinstance(cone, str):
        raise InvalidInputError(f"{source}: 'cone' must be a string such as 'pyramid:8'")
    model = data.get("model")
    if model is not None and model not in ("frictionless", "hard", "soft"):
        raise InvalidInputError(f"{source}: 'model' must be frictionless, hard or soft")
    obj = data.get("object")
    return GraspDocument(
        points=np.array(pts),
        normals=np.array(nrm),
        mu=np.array(mus),
        cone=cone,
        model=model,
        torsion=np.array(tors),
        torque_reference=ref_a,
        torque_scale=None if scale is None else float(scale),
        object=obj if isinstance(obj, str) else None,
        source=source,
    )


def read_grasp(path: str | os.PathLike[str], *, normals_optional: bool = False) -> GraspDocument:
    """Read a grasp JSON document.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    GraspDocument

    Raises
    ------
    InvalidInputError
        Missing file, malformed JSON or a malformed document; the message names the file.
    """
    data = read_json(path, "a grasp .json document")
    return parse_grasp(data, str(path), normals_optional=normals_optional)


GRASP_DOCUMENT_KINDS = (
    "a grasp document (``contacts``: the output of grip, analyze, concurrent, a plan result)",
    "a list of results (``results``: plan --json; or a JSON list of grasp documents)",
    "JSON lines (.jsonl / .ndjson), one grasp document per line",
    "gripper poses (``poses``: poses --json; each pose's two contacts as soft fingers)",
    "a dataset row (``points`` and ``normals``, as read_dataset gives them, e.g. row.to_json())",
)
"""Every document kind from which :func:`grasp_documents` takes grasps."""


def _row_document(row: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    """A dataset row (or a pose: points and normals as arrays) as a grasp document."""
    P, N = row.get("points", row.get("contacts")), row.get("normals")
    if not isinstance(P, list) or not isinstance(N, list) or len(P) != len(N):
        raise InvalidInputError("a grasp given by points and normals needs two lists of the same length")
    doc = {k: v for k, v in row.items() if k not in ("points", "normals", "contacts", "forces")}
    for k in ("mu", "cone", "model", "torsion", "object", "torque_reference", "torque_scale", "dimension"):
        if k not in doc and k in top:
            doc[k] = top[k]
    doc["contacts"] = [{"point": p, "normal": n} for p, n in zip(P, N, strict=True)]
    return doc


def grasp_documents(data: Any, source: str = "<grasp>") -> list[dict[str, Any]]:
    """Every grasp of a decoded document of any kind a command writes (:data:`GRASP_DOCUMENT_KINDS`).

    Fields the items leave out (``mu``, ``cone``, ``object``, the torque frame) are taken from the
    enclosing document. Each returned dict is a grasp document for :func:`parse_grasp`.

    Raises
    ------
    InvalidInputError
        A document of none of these kinds, naming what was found and what is expected.
    """
    expected = "expected " + "; or ".join(GRASP_DOCUMENT_KINDS)
    if isinstance(data, list):
        items, top = data, {}
    elif not isinstance(data, dict):
        raise InvalidInputError(f"{source}: a {type(data).__name__} is not a grasp; {expected}")
    elif "contacts" in data:
        return [data]
    elif isinstance(data.get("results"), list):
        items, top = data["results"], data
    elif isinstance(data.get("poses"), list):
        st = data.get("settings")
        settings: dict[str, Any] = st if isinstance(st, dict) else {}
        top = {**data, "model": "soft", "torsion": settings.get("torsion", 0.0), "cone": "pyramid:8"}
        items = data["poses"]
    elif "points" in data and "normals" in data:
        items, top = [data], {}
    else:
        raise InvalidInputError(f"{source}: a JSON object with the keys {sorted(data)[:8]} is not a grasp; "
                                f"{expected}")
    out: list[dict[str, Any]] = []
    for i, it in enumerate(items):
        if not isinstance(it, dict):
            raise InvalidInputError(f"{source}: item {i} is a {type(it).__name__}, not a grasp; {expected}")
        if isinstance(it.get("contacts"), list) and all(isinstance(c, dict) for c in it["contacts"]):
            doc = dict(it)
            for k in ("mu", "cone", "model", "torsion", "object", "torque_reference", "torque_scale"):
                if k not in doc and k in top:
                    doc[k] = top[k]
            out.append(doc)
        elif "normals" in it and ("points" in it or "contacts" in it):
            out.append(_row_document(it, top))
        else:
            raise InvalidInputError(f"{source}: item {i} has no contacts; {expected}")
    if not out:
        raise InvalidInputError(f"{source}: no grasps in it")
    return out


def read_grasps(path: str | os.PathLike[str], *, normals_optional: bool = False) -> list[GraspDocument]:
    """Every grasp of a file of any kind a command writes (see :func:`grasp_documents`), validated."""
    docs = read_grasp_dicts(path)
    return [parse_grasp(d, f"{path}" if len(docs) == 1 else f"{path} grasp {i}",
                        normals_optional=normals_optional) for i, d in enumerate(docs)]


def read_grasp_dicts(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The grasp documents (dicts, not yet validated) of a file of any kind a command writes."""
    p = Path(path)
    if p.suffix.lower() in (".jsonl", ".ndjson"):
        if not p.is_file():
            raise InvalidInputError(f"{p}: no such file; pass the path of a .jsonl file of grasp documents")
        try:
            lines = p.read_text(encoding="utf-8").splitlines()
        except UnicodeDecodeError:
            raise InvalidInputError(f"{p}: not a UTF-8 text file; expected JSON lines of grasps") from None
        docs: list[dict[str, Any]] = []
        for n, line in enumerate(lines, 1):
            if not line.strip():
                continue
            try:
                docs += grasp_documents(json.loads(line), f"{p} line {n}")
            except json.JSONDecodeError as exc:
                raise InvalidInputError(f"{p}: line {n} is not valid JSON ({exc.msg})") from None
        if not docs:
            raise InvalidInputError(f"{p}: no grasps in it")
    else:
        docs = grasp_documents(read_json(p, "a grasp .json document"), str(p))
    return docs


def read_json(path: str | os.PathLike[str], what: str = "a .json document") -> Any:
    """Read a JSON file; every failure is an :class:`InvalidInputError` naming the file and ``what``."""
    p = Path(path)
    if not p.exists():
        raise InvalidInputError(f"{p}: no such file; pass the path of {what}")
    if p.is_dir():
        raise InvalidInputError(f"{p}: is a directory, not {what}")
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except UnicodeDecodeError:
        raise InvalidInputError(f"{p}: not a UTF-8 text file; expected {what}") from None


def read_points(path: str | os.PathLike[str], dimension: int = 2) -> FloatArray:
    """Read a point set: a JSON list of ``[x, y]`` (or ``{"points": [...]}``), ``.npy``, or ``.csv``/``.txt``.

    Raises
    ------
    InvalidInputError
        Missing file, unknown extension, malformed content, or not ``(m, dimension)`` finite numbers.
    """
    from ._validate import real_array

    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such file; pass a point file (.json, .npy, .csv or .txt)")
    ext = p.suffix.lower()
    try:
        if ext == ".json":
            data = json.loads(p.read_text(encoding="utf-8"))
            if isinstance(data, dict):
                data = data.get("points", data.get("vertices"))
            pts = data
        elif ext == ".npy":
            pts = np.load(p, allow_pickle=False)
        elif ext in (".csv", ".txt", ".xy"):
            pts = np.loadtxt(p, delimiter="," if ext == ".csv" else None, ndmin=2)
        else:
            raise InvalidInputError(f"{p}: unknown point file type {ext or '(none)'}; use .json, .npy, .csv "
                                    "or .txt")
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except UnicodeDecodeError:
        raise InvalidInputError(f"{p}: not a UTF-8 text file") from None
    except ValueError as exc:
        why = str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__
        raise InvalidInputError(f"{p}: cannot read numbers from it ({why})") from None
    return real_array(pts, f"{p}: points", ndim=2, last=dimension,
                      what=f"an (m, {dimension}) array of points")


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write text so that readers see either the old file or the complete new one.

    Parameters
    ----------
    path : path-like
    text : str
    """
    from ._output import atomic_output

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(p, nonempty=False) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def _default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def _clean(o: Any) -> Any:
    if isinstance(o, float) and not np.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def dumps(obj: Any) -> str:
    """JSON text of ``obj`` (numpy values converted; non-finite floats become ``null``)."""
    return json.dumps(_clean(json.loads(json.dumps(obj, default=_default, allow_nan=True))),
                      indent=2, allow_nan=False)


def write_json(path: str | os.PathLike[str], obj: Any) -> None:
    """Atomically write ``obj`` as JSON (see :func:`dumps`)."""
    atomic_write_text(path, dumps(obj) + "\n")
