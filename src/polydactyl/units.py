"""Units and plausible sizes: a warning when an object's size does not fit the hardware it is used with.

A mesh file carries no unit. polydactyl keeps a file's numbers unless told (``units=`` / ``--units``, see
:func:`polydactyl.load`), but a gripper, a hand or a simulation with real masses reads them as metres: a duck
2 file units across becomes a 2 m duck. These checks name the mismatch and the fix; they never change the
object.

* a parallel-jaw gripper: the object is more than ``10x`` its stroke (``max_opening``) across, or smaller
  than its pad;
* a hand: more than ``10x`` its span (twice its reach), or smaller than a fingertip;
* a fingertip simulation (``verify``, with the default 0.5 kg object): more than 2 m or less than 2 mm
  across.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["extent", "physics_size_warnings", "size_warnings"]

_SUGGEST = (("mm", "millimetres", 1e-3), ("cm", "centimetres", 1e-2), ("in", "inches", 0.0254))


def extent(obj: Any) -> float:
    """The largest side of the object's axis-aligned bounding box (its own units)."""
    if hasattr(obj, "vertices"):
        v = np.asarray(obj.vertices, dtype=np.float64)
        return float(np.ptp(v, axis=0).max())
    return 2.0 * float(obj.largest_radius)


def _fix(size: float, lo: float, hi: float, obj: Any) -> str:
    declared = getattr(obj, "units", None)
    if size > hi:
        for unit, word, f in _SUGGEST:
            if lo <= size * f <= hi:
                where = "" if declared is None else " (or a smaller --scale)"
                return f"if its file is in {word}, add --units {unit}{where}"
        return f"resize it with --scale {hi / size:.3g} or less"
    return f"resize it with --scale {lo / max(size, 1e-300):.3g} or more, or declare its --units"


def size_warnings(obj: Any, hardware: Any) -> list[str]:
    """Warnings when ``obj`` is implausibly large or small for ``hardware`` (a gripper or hand spec).

    Returns
    -------
    list of str
        Empty when the size is plausible; else one sentence naming the sizes and the fix.
    """
    size = extent(obj)
    name = getattr(obj, "name", "the object")
    unit = "m" if getattr(obj, "units", None) == "m" else "file units, read as metres"
    if getattr(hardware, "kind", "parallel_jaw") == "hand":
        span, small = 2.0 * float(hardware.reach), 2.0 * float(hardware.fingertip_radius)
        what = f"the {hardware.name} hand's span of {span:.3g} m"
    else:
        span = float(hardware.max_opening)
        small = min(float(hardware.pad_width), float(hardware.pad_height))
        what = f"the {hardware.name} gripper's stroke of {span:.3g} m"
    if size > 10.0 * span:
        fix = _fix(size, small, 10 * span, obj)
        return [f"{name} is {size:.3g} across ({unit}), more than 10x {what}: {fix}"]
    if size < small:
        return [f"{name} is {size:.3g} across ({unit}), smaller than the {hardware.name}'s "
                f"{small:.3g} m pad: {_fix(size, small, 10 * span, obj)}"]
    return []


def physics_size_warnings(obj: Any, lo: float = 2e-3, hi: float = 2.0) -> list[str]:
    """Warnings when ``obj`` is outside ``[lo, hi]`` metres across for a simulation with real masses."""
    size = extent(obj)
    if lo <= size <= hi:
        return []
    name = getattr(obj, "name", "the object")
    unit = "m" if getattr(obj, "units", None) == "m" else "file units, read as metres"
    side = "more" if size > hi else "less"
    bound = hi if size > hi else lo
    return [f"{name} is {size:.3g} across ({unit}), {side} than the {bound:g} m the simulation's real "
            f"masses and forces are meant for: {_fix(size, lo, hi, obj)}"]
