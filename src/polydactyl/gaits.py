r"""Finger gaits: rotate a smooth planar object by any angle with 3 or 4 point fingers, never letting go.

After Hong, Lafferriere, Mishra and Tan (1990), sections 3–5. The model:

* the object is a smooth convex closed curve (A1), turned about its reference origin by the angle ``phi``
  (its position stays put); fingers are points (A2) with Coulomb friction ``mu > 0`` (A3);
* a finger in contact keeps its material point ``s`` (the curve parameter) — no sliding, no rolling; a free
  finger hovers over a boundary point ``s`` at the standoff ``h`` outside the object and moves along it;
* the hand's limit (A4): every pair direction ``P_i - P_j`` is followed continuously through the whole gait
  (free fingers move continuously too, so its unwrapped angle is defined at every state); over the states
  where *both* fingers touch, it must stay within an interval of width ``range``. Fingers never come closer
  than ``min_gap`` (so every direction is defined); "arbitrarily close" fingers are ``min_gap`` apart, which
  is the slack Hong et al.'s ``pi`` and ``pi/2`` need;
* the cyclic order of the fingers along the boundary never changes (A5).

Three gaits (the rotation's sign is the target's; fingers walk the other way round the object):

* ``three`` (Proposition 4.2): an antipodal pair ``(a, b)`` holds, the third finger next to ``b``; the object
  turns by ``pi``; then each finger in turn walks half-way round to land next to another, the other two (a
  near-antipodal pair) holding. Every pair direction sweeps ``pi`` and comes back.
* ``pairs`` (Remark 5.6): two fingers hold an antipodal pair and turn the object until the next antipodal
  chord lies where theirs was; the other two land there, the first two walk over and land beside them, and
  the other two walk on to the next chord. Needs the largest angle between consecutive antipodal chords
  (``pi/2`` for the ellipse's axes).
* ``cyclic`` (Remark 5.8): three fingers hold a concurrent-normal grasp (Theorem 5.3), the object turns by
  ``pi/2``, and each finger takes the place of its neighbour, the fourth closing the cycle.

:func:`check` is independent of the planner: it re-derives every point from the object, the pose and ``s``,
and decides force closure with :func:`polydactyl.force_closure`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._typing import FloatArray
from ._validate import real_scalar
from .errors import InvalidInputError
from .wrench import rotation, rotations

__all__ = ["Gait", "GaitCheck", "GaitRangeError", "check", "plan_gait", "STYLES"]

STYLES = ("three", "pairs", "cyclic")
_TURN = math.radians(1.0)  # largest object turn per state
_FREE_STEP = 0.01  # largest free-finger move per state, fraction of the perimeter


class GaitRangeError(InvalidInputError):
    """The requested range is too small for the gait; ``needed`` is the smallest that works (radians)."""

    def __init__(self, message: str, needed: float) -> None:
        super().__init__(message)
        self.needed = needed


MAX_ROTATE = 20 * 2 * math.pi
"""Largest rotation one plan may ask for (20 turns; 720 degrees take about a second)."""

def _curve(obj: Any) -> tuple[Any, str]:
    from .objects import load
    from .objects.smooth import Curve

    c = load(obj)
    if not isinstance(c, Curve):
        raise InvalidInputError(
            f"finger gaits need a smooth closed curve (ellipse:..., superellipse:..., fourier:... or a JSON "
            f"curve); {getattr(c, 'name', obj)} is a {getattr(c, 'kind', type(c).__name__)}"
        )
    k = c.curvature(np.linspace(0, c.period, 2048, endpoint=False))
    if np.any(k < -1e-9 * float(np.abs(k).max())):
        raise InvalidInputError(f"{c.name}: the gaits here need a convex curve (its curvature is "
                                f"{float(k.min()):.3g} somewhere)")
    return c, (obj if isinstance(obj, str) else c.name)


@dataclass(frozen=True)
class Gait:
    """A planned gait: states dense enough to check (see the module docstring).

    Attributes
    ----------
    object : str
        The object's spec (or name).
    fingers : int
    mu : float
    range : float
        The hand's limit (radians) the gait was planned for.
    needed_range : float
        The widest pair window the gait uses (radians): the smallest range this gait works with.
    style : str
    total_rotation : float
        Radians, signed (positive counter-clockwise).
    min_gap, standoff : float
        Smallest finger distance; a free finger's distance outside the boundary.
    states : list of dict
        ``{"angle", "position", "fingers": [{"point", "contact", "s"}]}``.
    curve : Curve
    """

    object: str
    fingers: int
    mu: float
    range: float
    needed_range: float
    style: str
    total_rotation: float
    min_gap: float
    standoff: float
    states: list[dict[str, Any]]
    curve: Any = field(repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (``polydactyl gait --json``)."""
        return {
            "object": self.object, "fingers": self.fingers, "mu": self.mu, "range": self.range,
            "needed_range": self.needed_range, "style": self.style, "total_rotation": self.total_rotation,
            "min_gap": self.min_gap, "standoff": self.standoff, "states": self.states,
        }


class _Builder:
    """Emits dense states: rotations of the object, lifts, landings and walks of free fingers."""

    def __init__(self, curve: Any, u0: list[float], contact: list[bool], standoff: float) -> None:
        self.c = curve
        self.L = float(curve.arc_length)
        self.u = [float(x) % self.L for x in u0]
        self.contact = list(contact)
        self.h = standoff
        self.phi = 0.0
        self.states: list[dict[str, Any]] = []
        # arc length -> parameter on a dense table (the checker re-derives points from the parameter)
        tt = np.linspace(0.0, curve.period, 1 << 16)
        self._tt, self._uu = tt, np.asarray(curve.arc_length_at(tt))
        self._uu[-1] = self.L
        r = float(np.linalg.norm(curve.point(np.linspace(0, curve.period, 512)), axis=-1).max()) + standoff
        self.turn = min(_TURN, 0.9 * _FREE_STEP * self.L / r)
        # the offset curve is longer where the boundary bends: walks keep each step below the limit
        self.kmax = float(curve.curvature(np.linspace(0, curve.period, 512)).max())
        self.emit()

    def param(self, u: float) -> float:
        return float(np.interp(u % self.L, self._uu, self._tt))

    def point(self, i: int) -> FloatArray:
        t = self.param(self.u[i])
        p = self.c.point(t)
        if not self.contact[i]:
            p = p - self.h * self.c.normal(t)
        return np.asarray(rotation(self.phi) @ p)

    def emit(self) -> None:
        fs = []
        for i in range(len(self.u)):
            fs.append({"point": self.point(i).tolist(), "contact": self.contact[i],
                       "s": self.param(self.u[i])})
        self.states.append({"angle": self.phi, "position": [0.0, 0.0], "fingers": fs})

    def rotate(self, delta: float) -> None:
        n = max(1, math.ceil(abs(delta) / self.turn - 1e-9))
        start = self.phi
        for j in range(1, n + 1):
            self.phi = start + delta * j / n
            self.emit()

    def lift(self, i: int) -> None:
        self.contact[i] = False
        self.emit()

    def land(self, i: int) -> None:
        self.contact[i] = True
        self.emit()

    def walk(self, i: int, target: float, direction: int) -> None:
        """Move free finger ``i`` along the boundary to arc length ``target``, ``direction`` +1 = ccw."""
        if self.contact[i]:
            raise AssertionError("walk a free finger")
        dist = ((target - self.u[i]) * direction) % self.L
        step = 0.9 * _FREE_STEP * self.L / (1 + self.h * self.kmax)
        n = max(1, math.ceil(dist / step))
        start = self.u[i]
        for j in range(1, n + 1):
            self.u[i] = (start + direction * dist * j / n) % self.L
            self.emit()


def _arc(c: Any, t: float) -> float:
    return float(c.arc_length_at(t))


def _antipodal_chords(c: Any, mu: float) -> list[tuple[float, float]]:
    """Antipodal double normals as arc-length pairs ``(u_a, u_b)`` (both orientations not repeated)."""
    from .synthesis.antipodal import double_normals

    out = []
    for p in double_normals(c, mu=mu):
        if p.antipodal and p.closure:
            out.append((_arc(c, p.params[0]), _arc(c, p.params[1])))
    if c.exceptional or not out:  # a disc: every diameter; take 8 (45 degrees apart)
        L = float(c.arc_length)
        out = [(L * j / 16, L * j / 16 + L / 2) for j in range(8)]
    return out


def _chord_angle(c: Any, ua: float, ub: float) -> float:
    pa = c.point(c.parameter_at(ua))
    pb = c.point(c.parameter_at(ub))
    d = pb - pa
    return math.atan2(float(d[1]), float(d[0]))


def _plan_three(c: Any, rotate: float, gap: float, standoff: float, mu: float) -> list[_Builder]:
    sg = 1 if rotate > 0 else -1
    out = []
    for (ua, ub), lam in itertools.product(_antipodal_chords(c, mu)[:4], (1.0, 0.5)):
        b = _Builder(c, [ua, ub, ub + sg * gap], [True, True, True], standoff)
        A, B, C = 0, 1, 2
        left = abs(rotate)
        while left > 1e-12:
            # where the walks will put the fingers: B beside A, A beside C, C beside B
            uB = b.u[A] + sg * gap
            uA = b.u[C] + sg * gap
            uC = uB + sg * gap
            # turn by about pi: lam = 1 puts the new A-B chord where the old one was, lam = 0.5 splits the
            # difference with the B-C pair (whose tangent drifts with the landings)
            turn = (sg * (_chord_angle(c, b.u[B], b.u[A]) - _chord_angle(c, uB, uA))) % (2 * math.pi)
            turn = math.pi + lam * (turn - math.pi)
            d = min(turn, left)
            b.rotate(sg * d)
            left -= d
            if left <= 1e-12:
                break
            for f, tgt in ((B, uB), (A, uA), (C, uC)):
                b.lift(f)
                b.walk(f, tgt, -sg)
                b.land(f)
        out.append(b)
    return out


def _pair_sequence(c: Any, mu: float, sg: int) -> list[tuple[float, float]]:
    """Antipodal chords in the order the pairs gait visits them (body chord angle moving by ``-sg``)."""
    chords = _antipodal_chords(c, mu)
    # directed chords, both orientations
    dirs = []
    for ua, ub in chords:
        dirs.append((ua, ub, _chord_angle(c, ua, ub)))
        dirs.append((ub, ua, _chord_angle(c, ub, ua)))
    return [(a, b) for a, b, _ in sorted(dirs, key=lambda x: -sg * x[2])]


def _plan_pairs(c: Any, rotate: float, gap: float, standoff: float, mu: float) -> list[_Builder]:
    L = float(c.arc_length)
    sg = 1 if rotate > 0 else -1
    seq = _pair_sequence(c, mu, sg)
    m = len(seq)
    out = []
    for start in range(min(m, 4)):
        q = [seq[(start + j) % m] for j in range(m)]

        def nxt(cur: tuple[float, float], cand: tuple[float, float]) -> tuple[float, float]:
            # orient the next chord so that its first end is met first walking -sg from cur's first end
            d0 = ((cand[0] - cur[0]) * -sg) % L
            d1 = ((cand[1] - cur[0]) * -sg) % L
            return cand if d0 < d1 else (cand[1], cand[0])

        Q0 = q[0]
        Q1 = nxt(Q0, q[1 % m])
        # fingers 0, 1 hold Q0; 2, 3 wait over Q1
        b = _Builder(c, [Q0[0], Q0[1], Q1[0], Q1[1]], [True, True, False, False], standoff)
        cur, nxt_q, k = Q0, Q1, 1
        left = abs(rotate)
        while left > 1e-12:
            land_q = (nxt_q[0] + sg * gap, nxt_q[1] + sg * gap)  # where fingers 0, 1 will land
            ang = sg * (_chord_angle(c, cur[1], cur[0]) - _chord_angle(c, land_q[1], land_q[0]))
            ang %= 2 * math.pi
            d = min(ang, left)
            b.rotate(sg * d)
            left -= d
            if left <= 1e-12:
                break
            b.land(2)
            b.land(3)
            b.lift(0)
            b.lift(1)
            b.walk(0, land_q[0], -sg)
            b.walk(1, land_q[1], -sg)
            b.land(0)
            b.land(1)
            k += 1
            after = nxt(nxt_q, q[k % m])
            b.lift(2)
            b.lift(3)
            b.walk(2, after[0], -sg)
            b.walk(3, after[1], -sg)
            cur = land_q
            nxt_q = after
        out.append(b)
    return out


def _plan_cyclic(c: Any, rotate: float, gap: float, standoff: float, mu: float) -> list[_Builder]:
    from .synthesis.antipodal import concurrent_grasp

    sg = 1 if rotate > 0 else -1
    out = []
    for alpha in (1.0, 0.75, 0.5, 0.25, 0.1):
        g = concurrent_grasp(c, alpha=alpha, mu=mu)
        if not g.closure:
            continue
        us = sorted(_arc(c, t) for t in g.params)
        if sg < 0:
            us = us[::-1]
        # holders at P1, P2, P3 (met in the +sg direction), the fourth waits just past P3
        b = _Builder(c, [us[0], us[1], us[2], us[2] + sg * gap], [True, True, True, False], standoff)
        slot = [0, 1, 2]  # finger at P1, P2, P3
        wait = 3
        left = abs(rotate)
        while left > 1e-12:
            d = min(math.pi / 2, left)
            b.rotate(sg * d)
            left -= d
            if left <= 1e-12:
                break
            f1, f2, f3 = slot
            b.land(wait)
            b.lift(f3)
            b.walk(f3, b.u[f2] + sg * gap, -sg)
            b.land(f3)
            b.lift(f2)
            b.walk(f2, b.u[f1] + sg * gap, -sg)
            b.land(f2)
            b.lift(f1)
            b.walk(f1, b.u[wait] + sg * gap, -sg)
            slot, wait = [f2, f3, wait], f1
        out.append(b)
    return out


def plan_gait(
    obj: Any,
    *,
    fingers: int = 3,
    rotate: float = 4 * math.pi,
    range: float = math.radians(190),  # noqa: A002 - the issue's name for the hand's limit
    mu: float = 0.3,
    style: str | None = None,
    gap: float | None = None,
    standoff: float | None = None,
) -> Gait:
    """Plan a finger gait that turns ``obj`` by ``rotate`` radians (signed) within the hand's ``range``.

    Parameters
    ----------
    obj : str or Curve
        A smooth strictly convex closed curve (``ellipse:2,1``, ``superellipse:...``, ``fourier:...``).
    fingers : 3 or 4
    rotate : float
        Target rotation in radians (any size; positive counter-clockwise).
    range : float
        The hand's limit (A4), radians.
    mu : float
        Friction coefficient (> 0).
    style : "three", "pairs" or "cyclic"
        Default: ``three`` for 3 fingers, ``pairs`` for 4.
    gap, standoff : float
        Smallest finger distance along the boundary and free fingers' standoff (default 0.5% and 0.4% of the
        perimeter).

    Raises
    ------
    GaitRangeError
        ``range`` is smaller than the gait needs on this object (the message and ``needed`` give the
        smallest range that works).
    InvalidInputError
        Bad arguments, or an object the gaits cannot handle.
    """
    rotate = real_scalar(rotate, "rotate")
    mu = real_scalar(mu, "mu", lo=0.0, hi=1e6)
    if range is not None:
        range = real_scalar(range, "range", lo=0.0, lo_open=True)
    c, name = _curve(obj)
    if fingers not in (3, 4):
        raise InvalidInputError("fingers must be 3 or 4")
    st = style or ("three" if fingers == 3 else "pairs")
    if st not in STYLES:
        raise InvalidInputError(f"style must be one of {', '.join(STYLES)}")
    if (st == "three") != (fingers == 3):
        raise InvalidInputError(f"the {st} gait uses {'3' if st == 'three' else '4'} fingers, not {fingers}")
    if not (mu > 0 and math.isfinite(mu)):
        raise InvalidInputError("mu must be > 0 (the gaits rely on friction, assumption A3)")
    if not (math.isfinite(rotate) and rotate != 0):
        raise InvalidInputError("rotate must be a finite non-zero angle")
    if abs(rotate) > MAX_ROTATE:
        raise InvalidInputError(f"rotate must be at most {MAX_ROTATE / (2 * math.pi):g} turns "
                                f"({MAX_ROTATE:.4g} rad) in one plan, got {rotate:.4g} rad; plan longer "
                                "rotations as successive gaits (the work grows with the angle)")
    if not (range > 0 and math.isfinite(range)):
        raise InvalidInputError("range must be > 0")
    L = float(c.arc_length)
    # the gap is the slack "arbitrarily close" fingers need; the landings creep by about a gap per half turn
    # in the three-finger gait, so long rotations need a smaller one: unless given, try 0.3%, 0.1%, 0.03% of
    # the perimeter (standoff 2/3 of the gap) and keep the first that gives a valid gait within the range
    gaps = [float(gap)] if gap is not None else [0.003 * L, 0.001 * L, 0.0003 * L]
    pairs = [(g, (2 / 3) * g if standoff is None else float(standoff)) for g in gaps]
    if any(not (0 < g < 0.05 * L and 0 < h < 0.05 * L) for g, h in pairs):
        raise InvalidInputError("gap and standoff must be positive and below 5% of the perimeter")
    planner = {"three": _plan_three, "pairs": _plan_pairs, "cyclic": _plan_cyclic}[st]
    best: tuple[float, Gait] | None = None
    failures = []
    for g, h in pairs:
        for b in planner(c, rotate, g, h, mu):
            gait = Gait(name, fingers, float(mu), float(range), math.nan, st, float(rotate), 0.8 * g, h,
                        b.states, c)
            chk = check(gait, range_limit=math.inf)
            if not chk.ok:
                failures.append(chk.errors[0])
                continue
            if best is None or chk.needed_range < best[0]:
                best = (chk.needed_range, gait)
        if best is not None and best[0] <= range + 1e-9:
            break
    if best is None:
        why = failures[0] if failures else "no candidate grasp"
        raise InvalidInputError(f"no valid {st} gait on {name} with mu={mu}: {why}")
    needed, gait = best
    if needed > range + 1e-9:
        raise GaitRangeError(
            f"range {math.degrees(range):.1f} degrees is too small for the {st} gait on {name}: it needs at "
            f"least {math.degrees(needed):.2f} degrees", needed)
    return Gait(name, fingers, float(mu), float(range), needed, st, float(rotate), gait.min_gap,
                gait.standoff, gait.states, c)


@dataclass(frozen=True)
class GaitCheck:
    """The checker's verdict.

    Attributes
    ----------
    ok : bool
    errors : list of str
        Every violation found (state index first), at most 50.
    needed_range : float
        The widest window of a pair direction over the states where both fingers touch (radians).
    pair_windows : dict
        ``"i-j": [lo, hi]`` (unwrapped radians) per pair that ever touches together.
    states : int
    total_rotation : float
        The object's accumulated rotation (radians).
    max_turn, max_free_step : float
        Largest object turn per state (radians) and free-finger move per state (fraction of the perimeter).
    """

    ok: bool
    errors: list[str]
    needed_range: float
    pair_windows: dict[str, list[float]]
    states: int
    total_rotation: float
    max_turn: float
    max_free_step: float


def check(gait: Gait | dict[str, Any], *, range_limit: float | None = None, tol: float = 1e-7) -> GaitCheck:
    """Verify every state and transition of a gait (independently of the planner).

    Checks: contacting fingers on the object's boundary at its pose (their point re-derived from ``s``); no
    finger inside the object; a finger in contact keeps ``s`` until it lets go, and contacts change only with
    the object and the finger at rest; force closure of the contacting fingers at every state
    (:func:`polydactyl.force_closure`, exact cones, ``mu``); the object turns by at most 1 degree and free
    fingers move at most 1% of the perimeter per state; fingers at least ``min_gap`` apart; every pair
    direction, unwrapped through all states, within a window of width ``range`` over the states where both
    fingers touch (``range_limit`` overrides; ``inf`` only measures); the cyclic order never changes; the
    rotation accumulates to ``total_rotation``.

    Parameters
    ----------
    gait : Gait or dict
        A planned gait or its JSON document.
    range_limit : float, optional
    tol : float
        Geometric tolerance, relative to the object's size.
    """
    from .closure import force_closure

    doc = gait.to_dict() if isinstance(gait, Gait) else gait
    try:
        c, _ = _curve(gait.curve if isinstance(gait, Gait) else doc["object"])
        k = int(doc["fingers"])
        mu = float(doc["mu"])
        rng = float(doc["range"]) if range_limit is None else float(range_limit)
        target = float(doc["total_rotation"])
        min_gap = float(doc.get("min_gap", 0.0))
        states = doc["states"]
        ang = np.array([float(s["angle"]) for s in states])
        pos = np.array([s["position"] for s in states], dtype=np.float64)
        P = np.array([[f["point"] for f in s["fingers"]] for s in states], dtype=np.float64)
        C = np.array([[bool(f["contact"]) for f in s["fingers"]] for s in states])
        S = np.array([[float(f["s"]) for f in s["fingers"]] for s in states])
    except (KeyError, TypeError, ValueError) as e:
        raise InvalidInputError(f"not a gait document: {e}") from None
    n = len(states)
    if P.shape != (n, k, 2) or n < 1:
        raise InvalidInputError(f"every state needs {k} fingers with 2D points")
    errs: list[str] = []

    def err(msg: str) -> None:
        if len(errs) < 50:
            errs.append(msg)

    L = float(c.arc_length)
    size = float(c.largest_radius)
    eps = tol * max(size, 1.0)
    # geometry: re-derive points
    R = rotations(ang)
    body = c.point(S)  # (n, k, 2)
    nb = c.normal(S)
    world = np.einsum("nij,nkj->nki", R, body) + pos[:, None, :]
    wn = np.einsum("nij,nkj->nki", R, nb)
    d_contact = np.linalg.norm(P - world, axis=-1)
    bad = C & (d_contact > eps)
    for i, j in np.argwhere(bad)[:10]:
        err(f"state {i}: finger {j} is in contact but {d_contact[i, j]:.3g} off the boundary point at s")
    # free fingers must not be inside: body-frame point, distance along the inward normal of its s
    Pb = np.einsum("nji,nkj->nki", R, P - pos[:, None, :])
    from matplotlib.path import Path as MplPath

    poly = MplPath(c.point(np.linspace(0, c.period, 4096, endpoint=False)))
    inside = poly.contains_points(Pb.reshape(-1, 2)).reshape(n, k) & ~C
    for i, j in np.argwhere(inside)[:10]:
        err(f"state {i}: free finger {j} is inside the object")
    # transitions
    if n > 1:
        turn = np.abs(np.diff(ang))
        for i in np.flatnonzero(turn > _TURN * (1 + 1e-9))[:10]:
            err(f"state {i + 1}: the object turns {math.degrees(turn[i]):.3g} degrees in one step "
                f"(at most 1)")
        step = np.linalg.norm(np.diff(P, axis=0), axis=-1) / L  # (n-1, k)
        free_move = ~C[1:] & ~C[:-1]
        for i, j in np.argwhere(free_move & (step > _FREE_STEP * (1 + 1e-6)))[:10]:
            err(f"state {i + 1}: free finger {j} moves {100 * step[i, j]:.3g}% of the perimeter in one step")
        keep = C[1:] & C[:-1]
        ds = np.abs(np.angle(np.exp(1j * (S[1:] - S[:-1]) * 2 * np.pi / c.period)))
        for i, j in np.argwhere(keep & (ds > 1e-9))[:10]:
            err(f"state {i + 1}: finger {j} slides along the object while in contact")
        change = C[1:] != C[:-1]
        moved = (np.abs(np.diff(ang)) > 1e-12) | (np.linalg.norm(np.diff(pos, axis=0), axis=-1) > eps)
        for i, j in np.argwhere(change & (moved[:, None] | (ds > 1e-9)))[:10]:
            err(f"state {i + 1}: finger {j} lands or lifts while it or the object moves")
        max_turn = float(turn.max())
        max_free = float(step[free_move].max()) if free_move.any() else 0.0
    else:
        max_turn = max_free = 0.0
    # force closure at every state, batched by the number of contacts
    ncon = C.sum(axis=1)
    for m in np.unique(ncon):
        idx = np.flatnonzero(ncon == m)
        if m < 2:
            for i in idx[:10]:
                err(f"state {i}: only {m} finger(s) in contact")
            continue
        pts = np.stack([P[i][C[i]] for i in idx])
        nrm = np.stack([wn[i][C[i]] for i in idx])
        res = force_closure(pts, nrm, mu, torque_scale=size)
        closed = np.atleast_1d(res.closure)
        for jj in np.flatnonzero(~closed)[:10]:
            err(f"state {idx[jj]}: the {m} contacting fingers are not force closure at mu={mu}")
    # pair directions: unwrap through all states, windows over states where both touch
    windows: dict[str, list[float]] = {}
    widest = 0.0
    for a in range(k):
        for b in range(a + 1, k):
            v = P[:, a] - P[:, b]
            dist = np.linalg.norm(v, axis=1)
            for i in np.flatnonzero(dist < min_gap * (1 - 1e-9))[:5]:
                err(f"state {i}: fingers {a} and {b} are {dist[i]:.3g} apart (min_gap {min_gap:.3g})")
            th = np.arctan2(v[:, 1], v[:, 0])
            jump = np.abs(np.angle(np.exp(1j * np.diff(th))))
            for i in np.flatnonzero(jump > math.radians(45))[:5]:
                err(f"state {i + 1}: the direction of fingers {a}-{b} jumps {math.degrees(jump[i]):.3g} "
                    f"degrees (states too coarse to follow it)")
            un = np.unwrap(th)
            both = C[:, a] & C[:, b]
            if both.any():
                lo, hi = float(un[both].min()), float(un[both].max())
                windows[f"{a}-{b}"] = [lo, hi]
                widest = max(widest, hi - lo)
                if hi - lo > rng + 1e-9:
                    err(f"pair {a}-{b}: its direction sweeps {math.degrees(hi - lo):.3f} degrees while both "
                        f"touch (range {math.degrees(rng):.3f})")
    # cyclic order of the fingers along the boundary (by s)
    def cyc(row: FloatArray) -> tuple[int, ...]:
        o = list(np.argsort(np.mod(row, c.period), kind="stable"))
        z = o.index(0)
        return tuple(o[z:] + o[:z])

    first = cyc(S[0])
    for i in range(n):
        if cyc(S[i]) != first:
            err(f"state {i}: the cyclic order of the fingers changed ({cyc(S[i])} instead of {first})")
            break
    total = float(ang[-1] - ang[0])
    if abs(total - target) > 1e-9 * max(1.0, abs(target)):
        err(f"the object turns {math.degrees(total):.6g} degrees in all, not the {math.degrees(target):.6g} "
            f"claimed")
    return GaitCheck(not errs, errs, widest, windows, n, total, max_turn, max_free)
