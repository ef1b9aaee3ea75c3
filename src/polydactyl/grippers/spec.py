"""Gripper and hand specs: small JSON files, shipped for common hardware, written by users for theirs.

The gripper frame (every pose polydactyl returns maps this frame into the object's frame):

* origin at the **TCP**, the point midway between the centres of the two pads when they touch the object;
* **z** the approach direction (from the palm toward the object), **x** the closing axis (the fingers move
  along -x and +x toward the origin), **y = z x x** along the pads' width;
* the flange (the hand's mounting face) at ``z = -tcp_offset``.

A parallel-jaw gripper is three boxes in that frame: two fingers, each ``thickness`` (x) by ``width`` (y) by
``length`` (z), their tips ``tip_beyond_tcp`` past the TCP along z and their inner faces at ``x = -+
opening / 2``; and a palm of ``extents`` (x, y, z) centred on the z axis just behind the fingers. The pad
is the part of the inner face that touches: ``pad.width`` (y) by ``pad.height`` (z), centred on the TCP.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import InvalidInputError

__all__ = ["BUILTIN_GRIPPERS", "GripperSpec", "HandSpec", "load_gripper"]

BUILTIN_GRIPPERS = {"franka": "franka.json", "panda": "franka.json", "robotiq_2f85": "robotiq_2f85.json",
                    "robotiq": "robotiq_2f85.json", "2f85": "robotiq_2f85.json", "generic": "generic.json",
                    "hand3": "hand3.json"}


MAX_LENGTH = 10.0
"""The largest length (metres) a spec may give: larger ones are a unit mistake (a stroke of 1e300)."""
MAX_FORCE = 1e5
"""The largest grip force (newtons) a spec may give."""


def _num(d: dict[str, Any], key: str, where: str, *, positive: bool = True, allow_zero: bool = False,
         hi: float = MAX_LENGTH) -> float:
    if key not in d:
        raise InvalidInputError(f"{where}: missing field {key!r} (see the generic spec: polydactyl poses "
                                "--gripper generic, or docs/grippers.md)")
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InvalidInputError(f"{where}: {key} must be a finite number, got {v!r}")
    if positive and (v < 0 or (v == 0 and not allow_zero)):
        raise InvalidInputError(f"{where}: {key} must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")
    if v > hi:
        unit = "N" if hi == MAX_FORCE else "m"
        raise InvalidInputError(f"{where}: {key} = {v!r} is more than {hi:g} {unit}; spec lengths are in "
                                "metres and forces in newtons")
    return float(v)


def _section(d: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    s = d.get(key)
    if not isinstance(s, dict):
        raise InvalidInputError(f"{where}: missing section {key!r} (an object with its dimensions)")
    return s


def _extents(s: dict[str, Any], where: str) -> FloatArray:
    e = s.get("extents")
    ok = isinstance(e, list) and len(e) == 3 and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and 0 < x <= MAX_LENGTH
        for x in e)
    if not ok:
        raise InvalidInputError(f"{where}: extents must be three positive lengths [x, y, z] of at most "
                                f"{MAX_LENGTH:g} m, got {e!r}")
    return np.asarray(e, dtype=np.float64)


@dataclass(frozen=True, eq=False)
class GripperSpec:
    """A parallel-jaw gripper (see the module docstring for the frame). Lengths in metres.

    Attributes
    ----------
    name, description : str
    max_opening, min_opening : float
        Stroke: the distance between the pads, fully open and fully closed.
    tcp_offset : float
        Flange to TCP along the approach axis.
    grip_force : float
        Closing force per finger (newtons) used by the shake test.
    palm_extents : (3,) float
    finger_thickness, finger_width, finger_length, tip_beyond_tcp : float
    pad_width, pad_height : float
    model : str or None
        The gripper's kinematic model for its true geometry (``gripper_poses(..., geometry="model")``): a
        built-in hand name (:func:`polydactyl.hands.load_hand`; ``franka`` names ``panda``, the Panda
        gripper's MJCF in robosuite) or an MJCF/URDF path.
    """

    name: str
    description: str
    max_opening: float
    min_opening: float
    tcp_offset: float
    grip_force: float
    palm_extents: FloatArray
    finger_thickness: float
    finger_width: float
    finger_length: float
    tip_beyond_tcp: float
    pad_width: float
    pad_height: float
    kind: str = "parallel_jaw"
    model: str | None = None

    @property
    def pad_clearance(self) -> float:
        """How far a contact keeps from sharp edges so the pad fits on the face: half its smaller side."""
        return 0.5 * min(self.pad_width, self.pad_height)

    def boxes(self, opening: float) -> list[tuple[str, FloatArray, FloatArray]]:
        """``(name, centre (3,), extents (3,))`` of the palm and the two fingers, in the gripper frame."""
        tip = self.tip_beyond_tcp
        L = self.finger_length
        t = self.finger_thickness
        zc = tip - 0.5 * L
        fe = np.array([t, self.finger_width, L])
        base = tip - L
        pe = self.palm_extents
        return [
            ("palm", np.array([0.0, 0.0, base - 0.5 * pe[2]]), pe.copy()),
            ("finger-", np.array([-0.5 * opening - 0.5 * t, 0.0, zc]), fe.copy()),
            ("finger+", np.array([0.5 * opening + 0.5 * t, 0.0, zc]), fe.copy()),
        ]

    def to_dict(self) -> dict[str, Any]:
        """The spec as its JSON file has it."""
        return {"name": self.name, "description": self.description, "kind": self.kind,
                "max_opening": self.max_opening, "min_opening": self.min_opening,
                "tcp_offset": self.tcp_offset,
                "grip_force": self.grip_force, "palm": {"extents": self.palm_extents.tolist()},
                "finger": {"thickness": self.finger_thickness, "width": self.finger_width,
                           "length": self.finger_length, "tip_beyond_tcp": self.tip_beyond_tcp},
                "pad": {"width": self.pad_width, "height": self.pad_height},
                **({"model": self.model} if self.model else {})}


@dataclass(frozen=True, eq=False)
class HandSpec:
    """A multi-finger hand, the simple honest version.

    ``fingers`` spherical fingertips of ``fingertip_radius``, each able to reach any point within ``reach``
    of the palm frame's origin on its +z side; the palm a box of ``palm_extents`` just below the origin
    (z <= 0). No joint kinematics: what is checked is reach and palm collision, not whether a particular
    hand's joints can get there.
    """

    name: str
    description: str
    fingers: int
    fingertip_radius: float
    reach: float
    palm_extents: FloatArray
    kind: str = "hand"

    def palm_box(self) -> tuple[FloatArray, FloatArray]:
        """Centre and extents of the palm box in the palm frame."""
        pe = self.palm_extents
        return np.array([0.0, 0.0, -0.5 * pe[2]]), pe.copy()

    def to_dict(self) -> dict[str, Any]:
        """The spec as its JSON file has it."""
        return {"name": self.name, "description": self.description, "kind": self.kind,
                "fingers": self.fingers, "fingertip_radius": self.fingertip_radius, "reach": self.reach,
                "palm": {"extents": self.palm_extents.tolist()}}


def _model(d: dict[str, Any], where: str) -> str | None:
    v = d.get("model")
    if v is None:
        return None
    if not isinstance(v, str) or not v.strip():
        raise InvalidInputError(f"{where}: model must be a hand name or an MJCF/URDF path, got {v!r}")
    return v


def parse_gripper(d: Any, where: str = "gripper spec") -> GripperSpec | HandSpec:
    """Validate a spec dictionary (the JSON file's content)."""
    if not isinstance(d, dict):
        raise InvalidInputError(f"{where}: a gripper spec is a JSON object, got {type(d).__name__}")
    kind = d.get("kind", "parallel_jaw")
    name = str(d.get("name", Path(where).stem))
    desc = str(d.get("description", ""))
    if kind == "hand":
        n = d.get("fingers")
        if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 10:
            raise InvalidInputError(f"{where}: fingers must be an integer in [2, 10], got {n!r}")
        return HandSpec(name, desc, n, _num(d, "fingertip_radius", where), _num(d, "reach", where),
                        _extents(_section(d, "palm", where), f"{where}: palm"))
    if kind != "parallel_jaw":
        raise InvalidInputError(f"{where}: kind must be 'parallel_jaw' or 'hand', got {kind!r}")
    f = _section(d, "finger", where)
    p = _section(d, "pad", where)
    spec = GripperSpec(
        name, desc, _num(d, "max_opening", where), _num(d, "min_opening", where, allow_zero=True),
        _num(d, "tcp_offset", where), _num(d, "grip_force", where, hi=MAX_FORCE),
        _extents(_section(d, "palm", where), f"{where}: palm"),
        _num(f, "thickness", f"{where}: finger"), _num(f, "width", f"{where}: finger"),
        _num(f, "length", f"{where}: finger"), _num(f, "tip_beyond_tcp", f"{where}: finger", allow_zero=True),
        _num(p, "width", f"{where}: pad"), _num(p, "height", f"{where}: pad"), model=_model(d, where))
    if spec.min_opening >= spec.max_opening:
        raise InvalidInputError(f"{where}: min_opening {spec.min_opening} must be below max_opening "
                                f"{spec.max_opening}")
    if spec.tip_beyond_tcp >= spec.finger_length:
        raise InvalidInputError(f"{where}: the TCP must lie on the fingers: tip_beyond_tcp "
                                f"{spec.tip_beyond_tcp} >= finger length {spec.finger_length}")
    if spec.pad_height > spec.finger_length or spec.pad_width > spec.finger_width * 1.5:
        raise InvalidInputError(f"{where}: the pad ({spec.pad_width} x {spec.pad_height}) does not fit on "
                                f"the finger ({spec.finger_width} x {spec.finger_length})")
    return spec


def load_gripper(spec: str | Path | dict[str, Any] | GripperSpec | HandSpec) -> GripperSpec | HandSpec:
    """A gripper spec: a built-in name (``franka``, ``robotiq_2f85``, ``generic``, ``hand3``), path, dict."""
    if isinstance(spec, (GripperSpec, HandSpec)):
        return spec
    if isinstance(spec, dict):
        return parse_gripper(spec)
    s = str(spec)
    if s.lower() in BUILTIN_GRIPPERS:
        res = resources.files("polydactyl.grippers").joinpath("specs", BUILTIN_GRIPPERS[s.lower()])
        text = res.read_text(encoding="utf-8")
        return parse_gripper(json.loads(text), s)
    p = Path(s)
    if not p.is_file():
        names = ", ".join(sorted(BUILTIN_GRIPPERS))
        raise InvalidInputError(f"gripper {s!r}: neither a built-in ({names}) nor a JSON file")
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidInputError(f"{p}: not a JSON gripper spec ({exc})") from None
    return parse_gripper(d, str(p))
