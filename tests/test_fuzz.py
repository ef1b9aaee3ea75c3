"""Hostile input: every public numeric function and every command either answers or raises a library error.

Three layers: (1) an exhaustive table of mutations (empty, NaN, infinity, complex, strings, booleans, objects,
ragged lists, wrong shapes, duplicates, 1e-300..1e300) of each argument of each public numeric function,
asserting that only :class:`PolydactylError` escapes; (2) hypothesis-generated grasps at scales 1e-90..1e90
and far from the origin, whose verdicts must equal the unit-scale verdict and whose certificates must pass an
independent re-check; (3) the command line on hostile arguments and files, asserting exit code 0 or 2 and
never a traceback.
"""

from __future__ import annotations

import importlib.util
import json
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.errors import PolydactylError

_T = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
P2 = np.c_[np.cos(_T), np.sin(_T)]
N2 = -P2
P3 = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]])
N3 = -P3


def _array_mutations(P):
    eye = np.zeros(P.shape, dtype=bool)
    eye.flat[0] = True
    return {
        "empty": np.empty((0,) + P.shape[1:]), "empty-batch": np.empty((0,) + P.shape), "list[]": [],
        "nan": np.where(eye, np.nan, P), "inf": np.where(eye, np.inf, P), "complex": P.astype(complex) + 1j,
        "strings": P.astype(str), "1e300": P * 1e300, "1e-300": P * 1e-300, "1e200": P * 1e200,
        "wrong-dim": np.c_[P, P[:, :1]], "scalar": 1.0, "none": None, "ragged": [[1, 2], [3]],
        "bool": P > 0, "objects": np.array([object()] * P.size).reshape(P.shape),
        "duplicate": np.r_[P, P[:1]], "flat": P.ravel(), "ints": P.astype(int),
    }


_SCALARS = {"complex": 1 + 1j, "string": "0.5", "nan": np.nan, "inf": np.inf, "negative": -1.0,
            "1e300": 1e300, "1e-300": 1e-300, "none": None, "list": [1, 2], "bool": True, "zero": 0.0,
            "object": object()}


def _calls():
    """(label, thunk) for every mutation of every argument of the public numeric functions."""
    out = []
    decisions = ["force_closure", "equilibrium", "epsilon", "volume", "min_singular_value", "grasp_matrix",
                 "resistance"]
    for name in decisions:
        f = getattr(pd, name)
        for P, N in ((P2, N2), (P3, N3)):
            d = P.shape[1]
            extra = {"direction": np.ones(3 if d == 2 else 6)} if name == "resistance" else {}

            def call(p, n, mu=0.3, f=f, extra=extra, **kw):
                return f(p, n, mu, **extra, **kw)

            for lab, A in _array_mutations(P).items():
                same = isinstance(A, np.ndarray) and A.shape == P.shape
                out.append((f"{name}({d}D points={lab})", lambda A=A, same=same, N=N, call=call:
                            call(A, N if same else A)))
                out.append((f"{name}({d}D normals={lab})", lambda A=A, P=P, call=call: call(P, A)))
            kws = ["mu", "torque_scale", "torque_reference"] + (
                ["cone"] if name not in ("grasp_matrix", "min_singular_value") else [])
            for kw in kws:
                for lab, v in _SCALARS.items():
                    if kw == "mu":
                        out.append((f"{name}({d}D mu={lab})", lambda v=v, P=P, N=N, call=call: call(P, N, v)))
                    else:
                        out.append((f"{name}({d}D {kw}={lab})",
                                    lambda v=v, kw=kw, P=P, N=N, call=call: call(P, N, **{kw: v})))
    for name in ("wrench", "wrench_map"):
        f = getattr(pd, name)
        for P in (P2, P3):
            for lab, A in _array_mutations(P).items():
                out.append((f"{name}(first={lab})", lambda A=A, P=P, f=f: f(A, P)))
                out.append((f"{name}(second={lab})", lambda A=A, P=P, f=f: f(P, A)))
            for lab, v in _SCALARS.items():
                out.append((f"{name}(torque_scale={lab})", lambda v=v, P=P, f=f: f(P, P, torque_scale=v)))
                out.append((f"{name}(torque_reference={lab})",
                            lambda v=v, P=P, f=f: f(P, P, torque_reference=v)))
    for N in (N2, N3):
        for lab, A in _array_mutations(N).items():
            out.append((f"friction_edges(normals={lab})", lambda A=A: pd.friction_edges(A, 0.3)))
        for lab, v in _SCALARS.items():
            out.append((f"friction_edges(mu={lab})", lambda v=v, N=N: pd.friction_edges(N, v)))
            out.append((f"friction_edges(cone={lab})", lambda v=v, N=N: pd.friction_edges(N, 0.3, v)))
    for name in ("hat", "tangent_basis"):
        f = getattr(pd, name)
        for lab, A in {**_array_mutations(P3), **_SCALARS}.items():
            out.append((f"{name}({lab})", lambda A=A, f=f: f(A)))
    for lab, A in _array_mutations(P2).items():
        out.append((f"cross2({lab})", lambda A=A: pd.cross2(A, P2)))
    X = np.random.default_rng(0).normal(size=(10, 3))
    w = np.full(10, 0.1)
    for name in ("caratheodory", "conic_caratheodory", "steinitz"):
        f = getattr(pd, name)
        for lab, A in _array_mutations(X).items():
            out.append((f"{name}(points={lab})", lambda A=A, f=f: f(A, w)))
        for lab, A in {**_array_mutations(w[:, None]), **_SCALARS}.items():
            A1 = A[:, 0] if isinstance(A, np.ndarray) and A.ndim == 2 and A.shape[1] == 1 else A
            out.append((f"{name}(weights={lab})", lambda A=A1, f=f: f(X, A)))
        for lab, v in _SCALARS.items():
            out.append((f"{name}(tol={lab})", lambda v=v, f=f: f(X, w, tol=v)))
            out.append((f"{name}(method={lab})", lambda v=v, f=f: f(X, w, method=v)))
    return out


_BOUND_S = 10.0  # every hostile call returns (an answer or a library error) within this


def test_public_functions_raise_only_library_errors():
    import time

    foreign, slow = [], []
    calls = _calls()
    assert len(calls) > 1000
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, thunk in calls:
            t0 = time.perf_counter()
            try:
                thunk()
            except PolydactylError:
                pass
            except Exception as exc:  # noqa: BLE001 - the point of the test
                foreign.append(f"{label}: {type(exc).__name__}: {str(exc)[:80]}")
            if time.perf_counter() - t0 > _BOUND_S:
                slow.append(label)
    assert not foreign, f"{len(foreign)} foreign exceptions:\n" + "\n".join(foreign[:30])
    assert not slow, f"calls over {_BOUND_S} s: {slow}"


_SCALARS_WIDE = {**_SCALARS, "huge-int": 10**12, "float-for-int": 2.5}


def _object_level_calls():
    """(label, function, args, kwargs) valid base calls of the object-level public functions."""
    from polydactyl import gaits, passive, regions
    from polydactyl.objects import Mesh, Polygon
    from polydactyl.synthesis import antipodal as ap

    box, ell = pd.load("box:2,1,0.5"), pd.load("ellipse:2,1")
    hexa, eld = pd.load("regular-polygon:6"), pd.load("ellipsoid:3,2,1")
    g = passive.PassiveGrasp.create([[0.5, 0], [-0.5, 0]], [[-1, 0], [1, 0]], 0.5, [[-1, 0], [1, 0]],
                                    stiffness=3 * np.eye(2))
    return [
        ("grip", pd.grip, (box,), {"kind": "closure", "budget": 1.0, "seed": 0, "finger_radius": 0.0,
                                   "clearance": 0.0}),
        ("grip-minimal", pd.grip, (hexa,), {"kind": "minimal", "budget": 0.5, "seed": 0}),
        ("plan", pd.plan, (box,), {"fingers": 3, "mu": 0.5, "top": 2, "budget": 0.5, "norm": "l1",
                                   "cone": "pyramid:8", "seed": 0}),
        ("min_enclosing_triangle", pd.min_enclosing_triangle, (hexa,), {"samples": 64, "tol": 1e-9}),
        ("grope", pd.grope, (hexa,), {"rotation": 0.0, "tol": 1e-6, "max_steps": 50, "samples": 256,
                                      "center": None}),
        ("parallel_jaw", pd.parallel_jaw, (ell,), {"direction": 0.1, "tol": 1e-9, "max_steps": 50,
                                                   "samples": 256}),
        ("force_closure_regions", regions.force_closure_regions, ("octahedron:1",),
         {"fingers": 4, "mu": 0.1, "pyramid": 8, "top": 2, "finger_radius": 0.0, "clearance": 0.0}),
        ("plan_gait", gaits.plan_gait, (ell,), {"fingers": 3, "rotate": 1.0, "mu": 0.3}),
        ("passive_sets", passive.passive_sets, (g,), {"resolution": 8, "refine": 1}),
        ("simulate", passive.simulate, (g, [0.0, 0.0, 0.0]), {"mass": 1.0, "max_time": None}),
        ("double_normals", ap.double_normals, (ell,), {"mu": 0.1, "grid": 64}),
        ("concurrent_grasp", ap.concurrent_grasp, (ell,), {"alpha": 1.0, "mu": 0.01, "starts": 3}),
        ("antipodal_edge_pairs", ap.antipodal_edge_pairs, (hexa,), {"mu": 0.1, "top": 3}),
        ("antipodal_face_pairs", ap.antipodal_face_pairs, (box,), {"mu": 0.1, "top": 3, "finger_radius": 0.0,
                                                                   "clearance": 0.0}),
        ("surface_double_normals", ap.surface_double_normals, (eld,), {"starts": 20, "tol": 1e-10}),
        ("three_finger_grasp", ap.three_finger_grasp, (eld,), {"alpha": 1.0, "mu": 0.01, "starts": 2}),
        ("four_finger_grasp", ap.four_finger_grasp, (eld,), {"mu": 0.1}),
        ("retention", pd.retention, (P2, N2, 0.3), {"subset": [0, 1, 2]}),
        ("gripper_poses", pd.gripper_poses, (pd.load("box:0.05,0.04,0.03"),),
         {"mu": 0.5, "top": 2, "pairs": 20, "angles": 4, "margin": 0.01}),
        ("Polygon.create", Polygon.create, (hexa.vertices,), {}),
        ("Mesh.create", Mesh.create, (box.vertices, box.faces), {}),
        ("load", pd.load, ("box:2,1,0.5",), {}),
        ("parse_cone", pd.parse_cone, ("pyramid:8",), {}),
        ("load_gripper", pd.load_gripper, ("franka",), {}),
    ]


@pytest.mark.slow
def test_object_level_functions_raise_only_library_errors():
    """Every argument of every object-level function, mutated: only library errors, and booleans, strings,
    complex numbers and objects are never accepted where numbers go."""
    pytest.importorskip("fcl")
    _mutate_all(_object_level_calls())


def _round3_calls(tmp):
    """Valid base calls of the functions the third campaign reached: physics, hands, grippers, datasets,
    the viewer, ICR."""
    import itertools

    import trimesh

    from polydactyl.icr import icr

    box = pd.load("box:0.1,0.06,0.04")
    doc = _closure_doc()
    planned = pd.plan(box, 3, 0.5, top=1, budget=0.5, seed=0).best
    out = [
        ("gripper_poses-r3", pd.gripper_poses, (box,), {"mu": 0.5, "top": 2, "pairs": 10, "angles": 2,
                                                        "perturbations": 4, "pose_error": (0.005, 0.05),
                                                        "seed": 0}),
        ("hand_poses", pd.hand_poses, (box,), {"mu": 0.5, "grasps": 1, "directions": 8, "rolls": 2,
                                               "budget": 0.3, "seed": 0}),
        ("icr", icr, (box, planned), {"mu": 0.5, "keep": 0.25, "cone": "pyramid:8", "max_faces": 100}),
    ]
    if importlib.util.find_spec("mujoco"):
        from pathlib import Path

        from polydactyl.physics import PhysicsSettings, verify, verify_passive

        fast = PhysicsSettings(random=2, ladder=(0.5,))
        passive = str(Path(__file__).parent.parent / "examples" / "passive" / "three_fingers_stiff.json")
        out += [("verify", verify, ("box:0.1,0.06,0.04", doc), {"settings": fast, "model": None, "mu": None,
                                                                "torsion": None, "seed": 0}),
                ("verify_passive", verify_passive, (passive,), {"kicks": 1, "seed": 0, "max_steps": 5000})]
    if importlib.util.find_spec("plotly"):
        from polydactyl.viz.web import view

        out.append(("view", view, ("box:0.1,0.06,0.04", doc), {"title": "t"}))
    if importlib.util.find_spec("pyarrow"):
        from polydactyl.dataset import DatasetOptions, build_dataset

        trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(tmp / "box.stl")
        fresh = itertools.count()

        def build(inputs, out=None, options=None, **kw):  # a fresh folder per call
            return build_dataset(inputs, tmp / f"ds{next(fresh)}" if out is None else out, options, **kw)

        out.append(("build_dataset", build, ([str(tmp / "box.stl")],),
                    {"options": DatasetOptions(tasks=("grips",)), "workers": 1, "resume": False,
                     "progress": False}))
    return out


@pytest.mark.slow
def test_round3_functions_raise_only_library_errors(tmp_path):
    """The fuzz table over verify, verify_passive, hand_poses, gripper_poses, icr, build_dataset and view:
    0 foreign exceptions, 0 silently accepted nonsense, 0 calls over 10 s."""
    pytest.importorskip("fcl")
    _mutate_all(_round3_calls(tmp_path))


_VALID_ODD = ("retention(subset=list)",  # [1, 2] is a valid subset
              "gripper_poses-r3(pose_error=list)",  # (1 m, 2 rad) are valid bounds
              "view(title=string)", "build_dataset(resume=bool)", "build_dataset(progress=bool)")


def _mutate_all(calls):
    import time

    foreign, coerced, slow = [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, f, args, kw in calls:
            f(*args, **kw)  # the base call works
            trials = [(f"{name}({k}={lab})", args, {**kw, k: v})
                      for k in kw for lab, v in _SCALARS_WIDE.items()]
            trials += [(f"{name}(arg{i}={lab})", args[:i] + (v,) + args[i + 1:], kw)
                       for i in range(len(args)) for lab, v in _SCALARS_WIDE.items()]
            for label, a, k in trials:
                t0 = time.perf_counter()
                try:
                    f(*a, **k)
                except PolydactylError:
                    continue
                except Exception as exc:  # noqa: BLE001 - the point of the test
                    foreign.append(f"{label}: {type(exc).__name__}: {str(exc)[:80]}")
                    continue
                finally:
                    if time.perf_counter() - t0 > _BOUND_S:
                        slow.append(label)
                if any(t in label for t in ("=complex", "=string", "=bool", "=object", "=list")) and \
                        label not in _VALID_ODD:
                    coerced.append(label)
    assert not foreign, f"{len(foreign)} foreign exceptions:\n" + "\n".join(foreign[:30])
    assert not coerced, "silently coerced: " + ", ".join(coerced)
    assert not slow, f"calls over {_BOUND_S} s: {slow}"


def test_strings_booleans_and_complex_are_not_coerced():
    for bad in ("0.5", True, 1 + 1j):
        with pytest.raises(pd.InvalidInputError):
            pd.force_closure(P2, N2, bad)
        with pytest.raises(pd.InvalidInputError):
            pd.force_closure(P2, N2, 0.3, torque_scale=bad)
    with pytest.raises(pd.InvalidInputError, match="strings"):
        pd.force_closure(P2.astype(str), N2, 0.3)


def test_empty_batches_give_empty_results():
    r = pd.force_closure(np.empty((0, 3, 2)), np.empty((0, 3, 2)), 0.3)
    assert r.closure.shape == (0,) and r.margin.shape == (0,)
    q = pd.epsilon(np.empty((0, 4, 3)), np.empty((0, 4, 3)), 0.3)
    assert q.value.shape == (0,)
    assert pd.friction_edges(np.empty((0, 3)), 0.3).shape == (0, 8, 3)


def _recheck(res, closure_expected=None):
    """Independent check of a decision's certificate on its own primitive wrenches."""
    W = np.asarray(res.primitive_wrenches)
    scale = np.abs(W).max()
    if res.closure:
        a = np.asarray(res.combination)
        assert np.all(a > 0)
        assert np.linalg.norm(a @ W) <= 1e-7 * scale * a.sum()
        assert np.linalg.matrix_rank(W, tol=1e-9 * scale) == W.shape[1]
    elif res.rank == W.shape[1]:
        c = np.asarray(res.direction)
        assert abs(np.linalg.norm(c) - 1) < 1e-9
        assert np.all(W @ c >= -1e-7 * scale), "failure certificate contradicts itself"


@given(st.integers(0, 2**32 - 1), st.integers(-90, 90), st.floats(-1e6, 1e6), st.sampled_from([2, 3]),
       st.sampled_from(["exact", "pyramid:8"]))
def test_verdicts_are_invariant_under_scale_and_translation(seed, exponent, shift, d, cone):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 6))
    P = rng.normal(size=(k, d))
    N = -P / np.linalg.norm(P, axis=1, keepdims=True) + 0.4 * rng.normal(size=(k, d))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    mu = float(rng.uniform(0, 0.8))
    ref = pd.force_closure(P, N, mu, cone=cone)
    s = 10.0 ** exponent
    moved = pd.force_closure(P * s + shift * s, N, mu, cone=cone)
    if not ref.boundary and not moved.boundary:
        assert bool(moved.closure) == bool(ref.closure)
        assert moved.margin == pytest.approx(ref.margin, rel=1e-6, abs=1e-9)
    if cone != "exact" or d == 2:
        _recheck(moved)


@given(st.integers(0, 3), st.integers(0, 6), st.integers(1, 4),
       st.sampled_from(["f8", "i8", "c16", "b1", "U8", "O"]), st.integers(-300, 300),
       st.one_of(st.floats(0, 2), st.sampled_from([float("nan"), float("inf"), -0.5])),
       st.integers(0, 2**32 - 1),
       st.sampled_from(["exact", "pyramid:8", "pyramid:3:circumscribed"]))
def test_random_arrays_give_library_errors_or_certified_answers(b, k, d, dtype, exponent, mu, seed, cone):
    """Random shapes, dtypes and magnitudes into the decisions and epsilon: a library error, or an answer
    whose certificate passes an independent re-check."""
    rng = np.random.default_rng(seed)
    shape = (b, k, d) if b else (k, d)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        P = rng.normal(size=shape) * 10.0 ** exponent
        N = -P / np.maximum(np.linalg.norm(P, axis=-1, keepdims=True), 1e-300)
        P, N = P.astype(dtype), N.astype(dtype) if dtype != "O" else N
    for f in (pd.force_closure, pd.equilibrium, pd.epsilon):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                r = f(P, N, mu, cone=cone)
            except PolydactylError:
                continue
        if f is pd.force_closure and not r.batched and (cone != "exact" or d == 2):
            _recheck(r)


# ----------------------------------------------------------------------------- the command line


@pytest.fixture
def hostile_files(tmp_path):
    f = {}
    (tmp_path / "binary.json").write_bytes(b"\xff\xfe\x00garbage\x80")
    f["binary"] = tmp_path / "binary.json"
    (tmp_path / "latin1.json").write_bytes('{"points": [[1, 2]], "x": "caf\xe9"}'.encode("latin-1"))
    f["latin1"] = tmp_path / "latin1.json"
    (tmp_path / "deep.json").write_text("[" * 100000 + "]" * 100000)
    f["deep"] = tmp_path / "deep.json"
    (tmp_path / "empty.json").write_text("")
    f["empty"] = tmp_path / "empty.json"
    (tmp_path / "junk.stl").write_bytes(bytes(range(256)) * 8)
    f["junk-stl"] = tmp_path / "junk.stl"
    (tmp_path / "junk.obj").write_text("v 1 2\nf 1 2 3 4 5\nnonsense\n")
    f["junk-obj"] = tmp_path / "junk.obj"
    (tmp_path / "list.json").write_text("[1, 2, 3]")
    f["list"] = tmp_path / "list.json"
    (tmp_path / "nan.json").write_text('{"contacts": [{"point": [NaN, 0], "normal": [1, 0]}], "mu": 0.3}')
    f["nan"] = tmp_path / "nan.json"
    g = {"contacts": [{"point": p.tolist(), "normal": n.tolist()} for p, n in zip(P2, N2, strict=True)],
         "mu": 0.3}
    (tmp_path / "grasp.json").write_text(json.dumps(g))
    f["grasp"] = tmp_path / "grasp.json"
    (tmp_path / "grasp3.json").write_text(json.dumps(_closure_doc()))
    f["grasp3"] = tmp_path / "grasp3.json"
    far = _closure_doc()
    far["contacts"] = [{**c, "point": [10 * x for x in c["point"]]} for c in far["contacts"]]
    (tmp_path / "far.json").write_text(json.dumps(far))
    f["far"] = tmp_path / "far.json"
    neg = {**_closure_doc(), "mu": -0.5}
    (tmp_path / "negmu.json").write_text(json.dumps(neg))
    f["negmu"] = tmp_path / "negmu.json"
    import trimesh

    (tmp_path / "objs").mkdir()
    trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(tmp_path / "objs" / "box.stl")
    f["objs"] = tmp_path / "objs"
    f["dir"] = tmp_path
    return f


_CLI = [a.split() for a in (
    "info {binary}",
    "info {latin1}",
    "info {deep}",
    "info {empty}",
    "info {junk-stl}",
    "info {junk-obj}",
    "info {list}",
    "info {dir}",
    "info nosuchshape:1",
    "info box:-1,1,1",
    "info box:nan,1,1",
    "info ellipse:1e-200,1e200",
    "info regular-polygon:2",
    "grip {binary}",
    "grip {deep}",
    "grip ellipse:1e-200,1e200",
    "grip box:2,1,0.5 --budget -1",
    "grip box:2,1,0.5 --budget nan",
    "grip box:2,1,0.5 --plot {dir}/g.xyz",
    "grip box:2,1,0.5 --plot /nonexistent/g.png",
    "grip box:2,1,0.5 --plot {dir}",
    "analyze {binary}",
    "analyze {deep}",
    "analyze {nan}",
    "analyze {list}",
    "analyze {grasp} --mu -1",
    "analyze {grasp} --cone pyramid:100000",
    "analyze {grasp} --cone banana",
    "quality {deep}",
    "quality {grasp} --task a,b",
    "antipodal box:2,1,0.5 --top -1",
    "antipodal {junk-stl}",
    "concurrent box:1,1,1",
    "plan box:2,1,0.5 --fingers 9",
    "plan box:2,1,0.5 --budget 1e12",
    "triangle box:1,1,1",
    "triangle {binary}",
    "grope box:2,1,0.5",
    "grope sphere",
    "grope ellipsoid:3,2,1",
    "grope box:2,1,0.5 --fingers 2",
    "grope regular-polygon:6 --animate {dir}/a.png",
    "gait box:1,1,1",
    "gait ellipse:2,1 --rotate 1e300",
    "regions {binary}",
    "passive {binary}",
    "passive {deep}",
    "demo --out /nonexistent/deeper/x",
    "demo --out {grasp}",
    "verify box:1,1,1 {binary}",
    "poses {junk-stl}",
    "poses box:0.05,0.05,0.05 --gripper nope",
    "dataset {binary} --out {grasp}",
    "verify box:0.1,0.06,0.04 {negmu}",
    "verify box:0.1,0.06,0.04 {far}",
    "verify box:0.1,0.06,0.04 {grasp3} --mu nan",
    "verify box:0.1,0.06,0.04 {empty}",
    "verify box:0.1,0.06,0.04 {list}",
    "verify box:1,1,1 {grasp}",
    "view box:0.1,0.06,0.04 {nan} --html {dir}/v.html",
    "view box:0.1,0.06,0.04 {far} --html {dir}/v.html",
    "view box:0.1,0.06,0.04 {binary} --html {dir}/v.html",
    "poses box:0.1,0.06,0.04 --gripper hand3 --shake",
    "poses box:0.1,0.06,0.04 --gripper hand3 --plot {dir}/p.png",
    "poses box:0.1,0.06,0.04 --gripper {grasp}",
    "dataset {objs} --out {dir}/ds1 --gripper foo",
    "dataset {objs} --out {dir}/ds2 --scheduler notaurl",
    "dataset {objs} --out {grasp}",
    "dataset {objs} --out /proc/nope/ds",
    "dataset {objs} --out {dir}/ds3 --gripper hand3 --tasks poses",
    "quality {list}",
    "quality {binary}",
    "regions box:0.1,0.06,0.04 --method icr --from {binary}",
    "regions box:0.1,0.06,0.04 --method icr --from {list}",
    "regions box:0.1,0.06,0.04 --method icr --from {far} --mu 0.5",
    "regions box:0.1,0.06,0.04 --method icr --from {grasp3} --mu 0.5",
    "passive {list}",
    "info regular-polygon:100000000",
    "info icosphere:100",
    "analyze {negmu}",
)]


@pytest.mark.parametrize("argv", _CLI, ids=[" ".join(a) for a in _CLI])
def test_cli_never_prints_a_traceback(argv, hostile_files, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = [a.format(**{k: str(v) for k, v in hostile_files.items()}) for a in argv]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rc = main(args)
    out, err = capsys.readouterr()
    assert "Traceback" not in err + out
    assert "internal error" not in err, err
    assert rc in (0, 2), (rc, err)
    if rc == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines and lines[0].startswith("polydactyl: error: "), err


_BASE_ARGS = {"info": ["box:2,1,0.5"], "analyze": ["{grasp}"], "grip": ["box:2,1,0.5"],
              "antipodal": ["ellipse:2,1"], "concurrent": ["ellipse:2,1"], "quality": ["{grasp}"],
              "plan": ["box:2,1,0.5", "--budget", "0.3"], "triangle": ["regular-polygon:6"],
              "grope": ["regular-polygon:6"], "demo": ["--out", "{dir}/demo", "--no-figure"],
              "gait": ["ellipse:2,1", "--rotate", "30"],
              "regions": ["octahedron:1", "--fingers", "4", "--mu", "0.1"],
              "poses": ["box:0.05,0.04,0.03", "--angles", "2", "--top", "1"],
              "verify": ["box:0.1,0.06,0.04", "{grasp3}"],
              "view": ["box:0.1,0.06,0.04", "{grasp3}", "--html", "{dir}/v.html"],
              "dataset": ["{objs}", "--out", "{dir}/dsx", "--tasks", "grips"],
              # the two-finger panda is refused after the options are read: cheap, and every option parsed
              "grasp": ["box:0.06,0.05,0.04", "--hand", "panda"]}
_HOSTILE_VALUES = ["nan", "-1", "1e300", "abc", "", "99999999999999999999"]


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(_BASE_ARGS))
def test_every_option_of_every_command_survives_hostile_values(name, hostile_files, capsys, tmp_path,
                                                               monkeypatch):
    """Each option of each command (from the click definitions, so new options are covered) with NaN,
    negative, huge, empty, non-numeric values: exit 0 or 2 and one line, never a traceback. One test per
    command, so that the runs spread over the test workers."""
    pytest.importorskip("fcl")
    import click

    monkeypatch.chdir(tmp_path)  # `demo --out nan` makes a folder called nan: not in the checkout

    from polydactyl.cli import cli

    if name == "demo":  # the folder's name is the question: one cheap step, not the whole tour each time
        import polydactyl.demo as demo

        monkeypatch.setattr(demo, "_STEPS", demo._STEPS[:1])
    subs = {k: str(v) for k, v in hostile_files.items()}
    bad, runs = [], 0
    cmd = cli.commands[name]
    options = [p for p in cmd.params if isinstance(p, click.Option) and not p.is_flag]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        base = [a.format(**subs) for a in _BASE_ARGS[name]]
        for p in options:
            for v in _HOSTILE_VALUES:
                rc = main([name, *base, p.opts[0], v])
                runs += 1
                err = capsys.readouterr().err
                if rc not in (0, 2) or "Traceback" in err or "internal error" in err:
                    bad.append(f"{name} {p.opts[0]} {v!r}: rc {rc}: {err.strip()[:120]}")
    assert options and runs == len(options) * len(_HOSTILE_VALUES)
    assert not bad, "\n".join(bad[:20])


# ---------------------------------------------------------------- round 3: resources, refusals, documents

_MEASURE = """
import atexit, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (12 << 30, 12 << 30))  # a regression fails here, not the machine
peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # noqa: E731
atexit.register(lambda: sys.stderr.write(f"\\nPEAK_KB {peak()}\\n"))
from polydactyl.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _run_measured(args, cwd, timeout=120):
    """Run a command in a fresh interpreter: (exit code, stdout, stderr, peak resident memory in GB)."""
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", _MEASURE, *args], cwd=cwd, capture_output=True, text=True,
                       timeout=timeout)
    peak = [int(ln.split()[1]) for ln in r.stderr.splitlines() if ln.startswith("PEAK_KB")]
    return r.returncode, r.stdout, r.stderr, (peak[-1] / 2**20 if peak else float("nan"))


def _big_grasp(path, n, dim):
    rng = np.random.default_rng(0)
    if dim == 2:
        t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
        P = np.c_[np.cos(t), np.sin(t)]
    else:
        P = rng.normal(size=(n, 3))
        P /= np.linalg.norm(P, axis=1)[:, None]
    path.write_text(json.dumps({"dimension": dim, "mu": 0.3, "contacts": [
        {"point": p.tolist(), "normal": (-p).tolist()} for p in P]}))
    return path


@pytest.mark.parametrize("method", ["auto", "highs"])
def test_analyze_50000_planar_contacts_in_linear_memory(tmp_path, method):
    """100,000 wrenches in R^3: an LP of that size, answered in well under 2 GB (it used to grow to 24 GB:
    a dense -I in the HiGHS form)."""
    g = _big_grasp(tmp_path / "g.json", 50_000, 2)
    rc, out, err, peak = _run_measured(["analyze", str(g), "--method", method, "--json"], tmp_path)
    assert rc == 0, err[-500:]
    doc = json.loads(out)
    assert doc["force_closure"] is True
    assert peak < 2.0, f"peak {peak:.2f} GB"


@pytest.mark.slow
def test_analyze_50000_spatial_contacts_exact_cones_in_linear_memory(tmp_path):
    """50,000 exact friction cones (an SOCP with 50,000 second-order cones), assembled sparse."""
    g = _big_grasp(tmp_path / "g.json", 50_000, 3)
    rc, out, err, peak = _run_measured(["analyze", str(g), "--json"], tmp_path)
    assert rc == 0, err[-500:]
    assert json.loads(out)["force_closure"] is True
    assert peak < 2.0, f"peak {peak:.2f} GB"


def _closure_doc(obj="box:0.1,0.06,0.04"):
    g = pd.grip(pd.load(obj), "closure")
    return {"dimension": 3, "object": obj, "mu": 0.0,
            "contacts": [{"point": p.tolist(), "normal": n.tolist()} for p, n in zip(g.points, g.normals,
                                                                                    strict=True)]}


def _round3_refusals():
    """(label, thunk, fragment of the expected message): nonsense that used to be accepted or crashed."""
    box = "box:0.1,0.06,0.04"
    doc = _closure_doc(box)
    neg = {**doc, "mu": -0.5}
    far = {**doc, "contacts": [{**c, "point": (np.asarray(c["point"]) * 10).tolist()}
                               for c in doc["contacts"]]}
    nan_doc = {**doc, "contacts": [{"point": [np.nan, 0, 0], "normal": [1, 0, 0]}] + doc["contacts"][1:]}
    out = []
    if importlib.util.find_spec("mujoco"):
        from pathlib import Path

        from polydactyl.physics import verify, verify_passive

        passive = str(Path(__file__).parent.parent / "examples" / "passive" / "three_fingers_stiff.json")
        out += [
            ("verify mu -0.5 in the file", lambda: verify(box, neg), "mu must be >= 0"),
            ("verify torsion nan", lambda: verify(box, doc, model="soft", torsion=np.nan), "torsion"),
            ("verify mu nan", lambda: verify(box, doc, mu=np.nan), "mu"),
            ("verify contacts 10x outside the box", lambda: verify(box, far), "off the surface"),
            ("verify an empty grasp", lambda: verify(box, (np.empty((0, 3)), np.empty((0, 3)))),
             "no contacts"),
            ("verify an empty document", lambda: verify(box, {"contacts": []}), "contacts"),
            ("verify_passive max_steps 0", lambda: verify_passive(passive, max_steps=0), "max_steps"),
            ("verify_passive max_steps 5", lambda: verify_passive(passive, max_steps=5), "max_steps"),
            ("verify_passive seed 'a'", lambda: verify_passive(passive, seed="a"), "seed"),
        ]
    if importlib.util.find_spec("fcl"):
        cube = pd.load("box:0.05,0.05,0.05")
        out += [
            ("gripper_poses pose_error nan", lambda: pd.gripper_poses(cube, pose_error=(np.nan, 0.1)),
             "pose_error"),
            ("gripper_poses pose_error of length 1", lambda: pd.gripper_poses(cube, pose_error=(0.1,)),
             "pose_error"),
            ("gripper_poses pose_error inf", lambda: pd.gripper_poses(cube, pose_error=(0.01, np.inf)),
             "pose_error"),
            ("gripper_poses seed 'a'", lambda: pd.gripper_poses(cube, seed="a"), "seed"),
        ]
    spec = {"name": "huge", "kind": "parallel_jaw", "max_opening": 1e300, "min_opening": 0, "tcp_offset": 0.1,
            "grip_force": 50, "palm": {"extents": [0.1, 0.1, 0.1]},
            "finger": {"thickness": 0.01, "width": 0.02, "length": 0.05, "tip_beyond_tcp": 0.0},
            "pad": {"width": 0.02, "height": 0.02}}
    out.append(("gripper spec with a 1e300 stroke", lambda: pd.load_gripper(spec), "more than 10 m"))
    if importlib.util.find_spec("plotly"):
        from polydactyl.viz.web import view

        out += [
            ("view a grasp with a NaN contact", lambda: view(box, nan_doc), "NaN"),
            ("view a grasp 10x off the box", lambda: view(box, far), "off the surface"),
        ]
    return out


_R3 = _round3_refusals()


@pytest.mark.parametrize("label,thunk,fragment", _R3, ids=[r[0] for r in _R3])
def test_round3_nonsense_is_refused(label, thunk, fragment):
    import time

    t0 = time.perf_counter()
    with pytest.raises(PolydactylError) as exc:
        thunk()
    assert fragment in str(exc.value), str(exc.value)
    assert time.perf_counter() - t0 < _BOUND_S


def test_round3_valid_documents_still_verify_and_view():
    """The new checks refuse nonsense only: the box's own closure grip verifies and draws."""
    doc = _closure_doc()
    pytest.importorskip("mujoco")
    from polydactyl.physics import verify

    v = verify("box:0.1,0.06,0.04", doc)
    assert v.holds
    pytest.importorskip("plotly")
    from polydactyl.viz.web import view

    assert view("box:0.1,0.06,0.04", doc) is not None


@pytest.mark.parametrize("side", [0.078, 0.079])
def test_round3_cube_fits_the_franka_stroke(side):
    """A 78 (79) mm cube fits the Franka's 80 mm stroke: pairs are tested by the narrowest chord between the
    faces' admissible regions, not by their centroids (sqrt(78^2 + 26^2) = 82.2 mm)."""
    pytest.importorskip("fcl")
    res = pd.gripper_poses(pd.load(f"box:{side},{side},{side}"), "franka", top=3)
    assert len(res.poses) == 3
    assert all(abs(p.width - side) < 1e-9 for p in res.poses)


def test_round3_triangle_gap_against_sampling():
    """The triangle-triangle distance of the pair filter against dense sampling of both triangles."""
    from polydactyl.grippers.poses import _triangle_gap

    rng = np.random.default_rng(3)
    T1 = rng.normal(size=(40, 3, 3))
    T2 = rng.normal(size=(40, 3, 3)) + np.array([3.0, 0, 0])
    got = _triangle_gap(T1, T2)
    u = rng.dirichlet(np.ones(3), size=4000)
    for i in range(len(T1)):
        a, b = u @ T1[i], u @ T2[i]
        from scipy.spatial import cKDTree

        d, _ = cKDTree(b).query(a)
        assert got[i] <= d.min() + 1e-12
        assert got[i] >= d.min() - 0.05 * (1 + d.min())


@pytest.mark.parametrize("what", ["object", "passive"])
def test_round3_non_utf8_files_are_library_errors(tmp_path, what):
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe\x00garbage\x80")
    if what == "object":
        with pytest.raises(PolydactylError, match="UTF-8"):
            pd.load(str(bad))
    else:
        pytest.importorskip("mujoco")
        from polydactyl.physics import verify_passive

        with pytest.raises(PolydactylError, match="UTF-8"):
            verify_passive(str(bad))


def _documents(tmp_path, capsys):
    """Every kind of document a command writes that holds grasps, for the 10 x 6 x 4 cm box."""
    box = "box:0.1,0.06,0.04"
    docs = {}
    for name, argv in (("grip", ["grip", box, "--json"]),
                       ("plan", ["plan", box, "--fingers", "3", "--top", "2", "--json"])):
        assert main(argv) == 0
        docs[name] = tmp_path / f"{name}.json"
        docs[name].write_text(capsys.readouterr().out)
    if importlib.util.find_spec("fcl"):
        assert main(["poses", box, "--top", "2", "--json"]) == 0
        docs["poses"] = tmp_path / "poses.json"
        docs["poses"].write_text(capsys.readouterr().out)
    plan = json.loads(docs["plan"].read_text())
    docs["jsonl"] = tmp_path / "plan.jsonl"
    docs["jsonl"].write_text("".join(json.dumps(r) + "\n" for r in plan["results"]))
    if importlib.util.find_spec("pyarrow"):
        import trimesh

        from polydactyl.dataset import DatasetOptions, build_dataset, read_dataset

        trimesh.creation.box(extents=(0.1, 0.06, 0.04)).export(tmp_path / "box.stl")
        build_dataset([tmp_path / "box.stl"], tmp_path / "ds", DatasetOptions(tasks=("antipodal",), top=2),
                      workers=1)
        _, grasps = read_dataset(tmp_path / "ds")
        docs["dataset-row"] = tmp_path / "row.json"
        docs["dataset-row"].write_text(grasps.iloc[0].to_json())
    return box, docs


def test_round3_every_grasp_reader_reads_every_document_kind(tmp_path, capsys):
    """analyze, quality, regions --from, verify and view read a grasp, plan results, JSON lines, gripper poses
    and a dataset row alike (quality and regions refused plan --json output that verify and view took)."""
    box, docs = _documents(tmp_path, capsys)
    readers = [["analyze", "{doc}"], ["analyze", box, "--grasp", "{doc}"],
               ["quality", "{doc}", "--object", box],
               ["regions", box, "--method", "icr", "--from", "{doc}", "--mu", "0.5", "--point-fingers"]]
    if importlib.util.find_spec("mujoco"):
        readers.append(["verify", box, "{doc}", "--workers", "1"])
    if importlib.util.find_spec("plotly"):
        readers.append(["view", box, "{doc}", "--html", str(tmp_path / "v.html")])
    bad = []
    for kind, path in docs.items():
        for r in readers:
            argv = [a.replace("{doc}", str(path)) for a in r]
            if kind == "grip" and argv[0] == "regions":
                argv[argv.index("--mu") + 1] = "0"  # a frictionless grip: frictionless regions
            rc = main(argv)
            err = capsys.readouterr().err
            if kind in ("poses", "dataset-row") and argv[0] == "regions":  # two soft fingers: said precisely
                if rc != 2 or "soft contacts" not in err:
                    bad.append(f"{kind}: regions: {rc}: {err.strip()[:200]}")
            elif rc != 0:
                bad.append(f"{kind}: {' '.join(argv[:2])}: {err.strip()[:200]}")
    assert not bad, "\n".join(bad)
    with pytest.raises(PolydactylError, match="expected a grasp document"):
        from polydactyl.io import grasp_documents

        grasp_documents({"vertices": [[0, 0], [1, 0], [0, 1]]}, "poly.json")


_MEASURE_MANY = """
import atexit, json, resource, sys, warnings
resource.setrlimit(resource.RLIMIT_AS, (12 << 30, 12 << 30))
peak = lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # noqa: E731
atexit.register(lambda: sys.stderr.write(f"\\nPEAK_KB {peak()}\\n"))
from polydactyl.cli import main
warnings.simplefilter("ignore")
codes = [main(a) for a in json.load(open(sys.argv[1]))]
sys.stderr.write(f"\\nCODES {json.dumps(codes)}\\n")
"""


@pytest.mark.slow
def test_round3_every_hostile_command_stays_under_2_gb(hostile_files, tmp_path):
    """The whole hostile command table in one fresh interpreter: its peak resident memory (the largest of
    any case) stays under 2 GB, and every case exits 0 or 2."""
    import subprocess
    import sys

    subs = {k: str(v) for k, v in hostile_files.items()}
    argvs = [[a.format(**subs) for a in argv] for argv in _CLI]
    (tmp_path / "cases.json").write_text(json.dumps(argvs))
    r = subprocess.run([sys.executable, "-c", _MEASURE_MANY, str(tmp_path / "cases.json")], cwd=tmp_path,
                       capture_output=True, text=True, timeout=900)
    codes = json.loads([ln for ln in r.stderr.splitlines() if ln.startswith("CODES")][-1].split(" ", 1)[1])
    peak = int([ln for ln in r.stderr.splitlines() if ln.startswith("PEAK_KB")][-1].split()[1]) / 2**20
    odd = [(" ".join(a), c) for a, c in zip(argvs, codes, strict=True) if c not in (0, 2)]
    assert not odd, odd
    assert peak < 2.0, f"peak {peak:.2f} GB"


def test_round3_left_from_the_previous_round():
    """The octahedron's regions at mu 1e-12 (4 fingers cannot hold it without friction: no region, quickly,
    with the reason); grips and plans far from the origin equal the centred ones; hostile sizes refused."""
    import time

    import trimesh

    from polydactyl.regions import force_closure_regions
    from polydactyl.synthesis import antipodal as ap

    t0 = time.perf_counter()
    res = force_closure_regions("octahedron:1", fingers=4, mu=1e-12, top=1, finger_radius=0)
    assert not res.results and res.reason and time.perf_counter() - t0 < _BOUND_S
    ref = None
    for off in (0.0, 1e3, 1e6):
        m = trimesh.creation.box(extents=(0.1, 0.06, 0.04))
        m.apply_translation([off, -off, 0.5 * off])
        o = pd.load((m.vertices, m.faces))
        got = (pd.plan(o, 3, 0.5, top=1, seed=0).best.epsilon, pd.grip(o, "minimal").margin)
        ref = ref or got
        assert got == pytest.approx(ref, rel=1e-6)
    with pytest.raises(PolydactylError, match="at most 100,000 sides"):
        pd.load("regular-polygon:100000000")
    with pytest.raises(PolydactylError, match="starts"):
        ap.concurrent_grasp(pd.load("ellipse:2,1"), starts=ap.MAX_STARTS_CURVE + 1)
    with pytest.raises(PolydactylError, match="starts"):
        ap.three_finger_grasp(pd.load("ellipsoid:3,2,1"), starts=ap.MAX_STARTS_SURFACE + 1)
    with pytest.raises(PolydactylError, match="starts"):
        ap.surface_double_normals(pd.load("ellipsoid:3,2,1"), starts=ap.MAX_STARTS_DOUBLE_NORMALS + 1)
