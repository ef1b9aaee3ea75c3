r"""The grasp files of public datasets, their frames, conversion between them, and relabelling.

Every dataset writes grasps in its own frame: where the gripper's origin is, which axis approaches and which
closes, whether a quaternion starts with ``w``, how the object is scaled and posed. :data:`REGISTRY` holds
the convention of each, with its source; :func:`read_grasps` and :func:`write_grasps` read and write the
files; :func:`convert` goes from one to another through one frame, polydactyl's (``docs/grippers.md``): a
parallel-jaw pose is the TCP frame in the object frame, origin midway between the pads, ``z`` the approach,
``x`` the closing axis, ``y = z x x``; a hand's is its palm (root) frame in the object frame, with joint
values by name.

:func:`relabel` certifies a foreign parallel-jaw grasp set on its object: each pose is placed open on the
mesh, checked for collision (FCL), and closed along its line of action, the closing axis through the TCP, as
Dex-Net closes its jaws (Mahler et al. 2017): each pad's contact is the first face the line meets coming
from that pad, with that face's normal. The two contacts are then decided (force closure as
two soft fingers, epsilon) exactly like :func:`polydactyl.gripper_poses`' own, optionally shaken in MuJoCo.
Hand configurations are relabelled with the hand's own model (:func:`polydactyl.hands.load_hand`): the hand
is posed at the file's palm frame and joint values, and every link whose collision geometry comes within
``contact_distance`` of the object (MuJoCo's distance between the link's geoms and the object's convex
pieces) makes a contact at the nearest surface point, with that face's inward normal, as
:func:`polydactyl.hands.hand_grasps` reports its own contacts. Those contacts are decided (force closure,
epsilon); a configuration outside the joint limits or deeper in the object than ``penetration_tolerance`` is
a negative, and with ``physics=True`` the file's pregrasp, grasp and squeeze targets are replayed with the
hand in MuJoCo (:func:`polydactyl.physics.verify_hand`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._typing import FloatArray
from .errors import InvalidInputError, MissingDependencyError

__all__ = ["REGISTRY", "Convention", "HandGrasps", "JawGrasps", "convert", "read_grasps", "relabel",
           "write_grasps"]


@dataclass(frozen=True)
class Convention:
    """One dataset's grasp convention.

    Attributes
    ----------
    name : str
    kind : {"parallel_jaw", "hand"}
    source : str
        The paper and the document the convention is taken from.
    files : str
        File layout and the fields read and written.
    frame : str
        The gripper (or palm) frame.
    to_tcp : (4, 4) float or None
        For parallel jaws: the TCP frame of polydactyl in the dataset's gripper frame, with ``t`` standing for
        the gripper's ``tcp_offset`` (flange to TCP): ``T_ours = T_theirs @ to_tcp(t)``.
    scale, object_pose : str
    """

    name: str
    kind: str
    source: str
    files: str
    frame: str
    scale: str
    object_pose: str
    axes: tuple[tuple[float, ...], ...] | None = None  # our x, y, z axes in their gripper frame (columns)
    origin: str = "tcp"  # their origin: "tcp" or "flange" (the TCP at +tcp_offset along the approach)

    def to_tcp(self, tcp_offset: float) -> FloatArray:
        """``M`` with ``T_ours = T_theirs @ M`` (parallel jaws)."""
        if self.axes is None:
            raise InvalidInputError(f"{self.name} grasps are hand configurations, not gripper poses")
        M = np.eye(4)
        M[:3, :3] = np.asarray(self.axes, dtype=np.float64).T
        if self.origin == "flange":
            M[:3, 3] = M[:3, 2] * tcp_offset
        return M

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"name": self.name, "kind": self.kind, "source": self.source, "files": self.files,
                "frame": self.frame, "scale": self.scale, "object_pose": self.object_pose,
                "origin": self.origin, "axes": None if self.axes is None else [list(a) for a in self.axes]}


_Z_APPROACH = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
# our x = their y, our y = their z, our z = their x
_X_APPROACH = ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))

REGISTRY: dict[str, Convention] = {c.name: c for c in (
    Convention(
        "polydactyl", "parallel_jaw",
        "polydactyl's own poses (docs/grippers.md): polydactyl poses --json",
        "JSON: {'gripper': {...} or name, 'poses': [{'pose': 4x4, 'width', 'opening', ...}]}",
        "origin at the TCP (midway between the pads), z approach, x closing, y = z x x",
        "the object at its loaded size", "identity: poses are in the object frame", _Z_APPROACH, "tcp"),
    Convention(
        "acronym", "parallel_jaw",
        "Eppner et al. 2021, ACRONYM (NVlabs/acronym, acronym_tools: load_grasps, create_gripper_marker)",
        "HDF5 per object: grasps/transforms (N, 4, 4), grasps/qualities/flex/object_in_gripper (N,), "
        "object/file, object/scale; or the JSON variant: transforms, quality_flex_object_in_gripper, "
        "object, object_scale",
        "the Franka hand's base (panda_hand) frame: origin at the flange, z approach, x closing; the TCP at "
        "z = tcp_offset (0.1034 m for the Franka hand)",
        "the mesh file scaled by object/scale", "identity: transforms are in the (scaled) mesh frame",
        _Z_APPROACH, "flange"),
    Convention(
        "graspgen", "parallel_jaw",
        "Murali et al. 2025, GraspGen (NVlabs/GraspGen, docs: the grasp dataset format)",
        "JSON per object: {'object': {'file', 'scale'}, 'grasps': {'transforms': (N, 4, 4), "
        "'object_in_gripper': (N,)}}",
        "the gripper's base link (for the Franka hand as in ACRONYM: origin at the flange, z approach, x "
        "closing)", "the mesh file scaled by object.scale", "identity", _Z_APPROACH, "flange"),
    Convention(
        "graspnet", "parallel_jaw",
        "Fang et al. 2020, GraspNet-1Billion (graspnetAPI: GraspGroup, plot_gripper_pro_max)",
        "NumPy (N, 17) per object or scene: score, width, height, depth, rotation (3 x 3, row-major), "
        "translation (3), object_id",
        "origin at the grasp centre between the fingers, x approach, y closing (width along y), z = x x y; "
        "the fingertips at x = depth",
        "the object model as distributed (metres)",
        "the camera frame of a scene: give object_pose (the object in that frame) to bring them to the "
        "object; identity for per-object files", _X_APPROACH, "tcp"),
    Convention(
        "multigrippergrasp", "parallel_jaw",
        "Casas Murrilo et al. 2024, MultiGripperGrasp (IRVLUTD/isaac_sim_grasping: "
        "docs/grasp_data_format.md)",
        "JSON per object-gripper pair: {'gripper', 'object_ID', 'pose': [[x, y, z, qw, qx, qy, qz], ...], "
        "'dofs': [...], 'result': [1 or 0, ...] after simulation}",
        "the gripper's base frame with the approach along its EF_axis (gripper_isaac_info.json); "
        "polydactyl reads grippers whose EF_axis is 3 (z) with x closing and the TCP at tcp_offset",
        "the object model as distributed", "identity: poses are in the object frame", _Z_APPROACH,
        "flange"),
    Convention(
        "polydactyl-hand", "hand",
        "polydactyl's own hand grasps (docs/hands.md): polydactyl grasp OBJECT --hand NAME --json",
        "JSON: {'hand': name, 'grasps': [{'palm_pose': 4x4, 'joints', 'pregrasp', 'squeeze': {joint name: "
        "value}, ...}]}",
        "the hand's root (palm) frame in the object frame, joints by name",
        "the object at its loaded size", "identity: palms are in the object frame"),
    Convention(
        "dexgraspnet", "hand",
        "Wang et al. 2023, DexGraspNet (PKU-EPIC/DexGraspNet: visualize_result.py, the qpos dictionary)",
        "NumPy object array per object of dicts {'scale', 'qpos': {'WRJTx', 'WRJTy', 'WRJTz', 'WRJRx', "
        "'WRJRy', 'WRJRz', joint name: angle, ...}}",
        "the hand's root: translation WRJT*, rotation from the Euler angles WRJR* (static x, y, z: "
        "R = Rz Ry Rx)", "the mesh scaled by scale", "identity: the root is in the (scaled) object frame"),
    Convention(
        "dexgraspbench", "hand",
        "Chen et al. 2025, BODex / DexGraspBench (JYChen18/DexGraspBench README: obj_path, obj_scale, "
        "obj_pose; pregrasp_qpos, grasp_qpos, squeeze_qpos)",
        "NumPy dict per grasp: obj_path, obj_scale, obj_pose [x, y, z, qw, qx, qy, qz], and three qpos "
        "arrays [x, y, z, qw, qx, qy, qz, joints...] (the hand's free root, then its joints in the model's "
        "order)", "the hand's root in the world", "the mesh scaled by obj_scale", "obj_pose in the world"),
)}


@dataclass
class JawGrasps:
    """Parallel-jaw grasps in polydactyl's frame (see the module)."""

    poses: FloatArray
    widths: FloatArray
    labels: FloatArray
    gripper: str = "franka"
    object_file: str | None = None
    object_scale: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.poses)


@dataclass
class HandGrasps:
    """Hand configurations: palm (root) frames in the object frame and joint values (see the module)."""

    palms: FloatArray
    joints: FloatArray
    joint_names: list[str] | None
    stages: dict[str, FloatArray] = field(default_factory=dict)
    object_file: str | None = None
    object_scale: float = 1.0

    def __len__(self) -> int:
        return len(self.palms)


# ------------------------------------------------------------------------------------------ rotations


def quat_wxyz_to_matrix(q: Any) -> FloatArray:
    """Rotation matrices of unit quaternions ``(..., 4)`` in the order w, x, y, z (normalised first)."""
    q = np.asarray(q, dtype=np.float64)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise InvalidInputError("a zero quaternion is not a rotation")
    w, x, y, z = np.moveaxis(q / n, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def matrix_to_quat_wxyz(R: Any) -> FloatArray:
    """Unit quaternions (w, x, y, z; w >= 0) of rotation matrices ``(..., 3, 3)``."""
    R = np.asarray(R, dtype=np.float64)
    flat = R.reshape(-1, 3, 3)
    out = np.empty((len(flat), 4))
    for i, m in enumerate(flat):
        # the largest of the four candidates is the stable one
        t = np.trace(m)
        cand = [t, m[0, 0], m[1, 1], m[2, 2]]
        k = int(np.argmax(cand))
        if k == 0:
            s = math.sqrt(max(t + 1.0, 0.0)) * 2
            q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        elif k == 1:
            s = math.sqrt(max(1.0 + m[0, 0] - m[1, 1] - m[2, 2], 0.0)) * 2
            q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        elif k == 2:
            s = math.sqrt(max(1.0 + m[1, 1] - m[0, 0] - m[2, 2], 0.0)) * 2
            q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        else:
            s = math.sqrt(max(1.0 + m[2, 2] - m[0, 0] - m[1, 1], 0.0)) * 2
            q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
        qa = np.asarray(q)
        out[i] = qa * (1 if qa[0] >= 0 else -1) / np.linalg.norm(qa)
    return out.reshape(R.shape[:-2] + (4,))


def euler_sxyz_to_matrix(a: Any) -> FloatArray:
    """``R = Rz(c) Ry(b) Rx(a)`` of static-frame angles ``(..., 3)`` (transforms3d's ``sxyz``)."""
    a = np.asarray(a, dtype=np.float64)
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    return np.stack([
        np.stack([cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx], -1),
        np.stack([sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx], -1),
        np.stack([-sy, cy * sx, cy * cx], -1)], -2)


def matrix_to_euler_sxyz(R: Any) -> FloatArray:
    """The inverse of :func:`euler_sxyz_to_matrix` (``b`` in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=np.float64)
    b = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    a = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    c = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([a, b, c], -1)


def _pose7(p: Any) -> FloatArray:
    """4x4 frames of ``[x, y, z, qw, qx, qy, qz]`` rows."""
    p = np.asarray(p, dtype=np.float64).reshape(-1, 7)
    T = np.tile(np.eye(4), (len(p), 1, 1))
    T[:, :3, :3] = quat_wxyz_to_matrix(p[:, 3:])
    T[:, :3, 3] = p[:, :3]
    return T


def _to_pose7(T: FloatArray) -> FloatArray:
    return np.concatenate([T[:, :3, 3], matrix_to_quat_wxyz(T[:, :3, :3])], axis=1)


# ------------------------------------------------------------------------------------------ reading


def _convention(fmt: str) -> Convention:
    if fmt not in REGISTRY:
        raise InvalidInputError(f"unknown grasp format {fmt!r}; choose from {', '.join(REGISTRY)}")
    return REGISTRY[fmt]


def _h5py() -> Any:
    try:
        import h5py
    except ImportError as exc:
        raise MissingDependencyError("ACRONYM's HDF5 files need h5py: pip install 'polydactyl[formats]'") \
            from exc
    return h5py


def _frames(T: Any, where: str) -> FloatArray:
    A = np.asarray(T, dtype=np.float64)
    if A.ndim != 3 or A.shape[1:] != (4, 4):
        raise InvalidInputError(f"{where}: expected (N, 4, 4) transforms, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise InvalidInputError(f"{where}: a transform holds NaN or infinity")
    R = A[:, :3, :3]
    err = np.abs(np.einsum("nij,nkj->nik", R, R) - np.eye(3)).max() if len(A) else 0.0
    if err > 1e-4:
        raise InvalidInputError(f"{where}: a transform's rotation is not orthonormal (error {err:.3g}); "
                                "is the array transposed or a different layout?")
    return A


def _gripper_tcp(gripper: str) -> float:
    from .grippers import GripperSpec, load_gripper

    g = load_gripper(gripper)
    if not isinstance(g, GripperSpec):
        raise InvalidInputError(f"{gripper} is a hand; parallel-jaw formats need a parallel-jaw gripper")
    return float(g.tcp_offset)


def read_grasps(path: str | Path, fmt: str, *, gripper: str = "franka", object_pose: Any = None,
                joint_names: list[str] | None = None) -> JawGrasps | HandGrasps:
    """Read a grasp file of a registered format into polydactyl's frame.

    Parameters
    ----------
    path : str or Path
    fmt : str
        A key of :data:`REGISTRY`.
    gripper : str
        The parallel-jaw gripper the poses are of (its ``tcp_offset`` places the TCP).
    object_pose : (4, 4) float, optional
        GraspNet-1Billion: the object's pose in the file's (camera) frame.
    joint_names : list of str, optional
        DexGraspBench: the names of the qpos joints (its files carry none).
    """
    conv = _convention(fmt)
    p = Path(path)
    if not p.is_file():
        raise InvalidInputError(f"{p}: no such grasp file")
    where = f"{p} ({fmt})"
    if conv.kind == "hand":
        return _read_hand(p, fmt, where, joint_names)
    tcp = _gripper_tcp(gripper)
    M = conv.to_tcp(tcp)
    widths: FloatArray
    labels: FloatArray
    obj_file, scale, extra = None, 1.0, {}
    if fmt == "acronym":
        if p.suffix.lower() in (".h5", ".hdf5"):
            h5 = _h5py()
            with h5.File(p, "r") as f:
                try:
                    T = np.asarray(f["grasps/transforms"])
                    labels = np.asarray(f["grasps/qualities/flex/object_in_gripper"], dtype=np.float64)
                except KeyError as exc:
                    raise InvalidInputError(f"{where}: not an ACRONYM file ({exc})") from None
                if "object/file" in f:
                    v = f["object/file"][()]
                    obj_file = v.decode() if isinstance(v, bytes) else str(v)
                if "object/scale" in f:
                    scale = float(np.asarray(f["object/scale"]))
        else:
            d = _json(p, where)
            T = np.asarray(d.get("transforms"))
            labels = np.asarray(d.get("quality_flex_object_in_gripper", [np.nan] * len(T)), dtype=np.float64)
            obj_file, scale = d.get("object"), float(d.get("object_scale", 1.0))
        widths = np.full(len(T), np.nan)
    elif fmt == "graspgen":
        d = _json(p, where)
        try:
            T = np.asarray(d["grasps"]["transforms"])
            raw = d["grasps"].get("object_in_gripper", [None] * len(T))
            labels = np.array([np.nan if x is None else float(x) for x in raw])
            obj_file, scale = d["object"].get("file"), float(d["object"].get("scale", 1.0))
        except (KeyError, TypeError, AttributeError) as exc:
            raise InvalidInputError(f"{where}: not a GraspGen file ({exc!r})") from None
        widths = np.full(len(T), np.nan)
    elif fmt == "graspnet":
        A = np.load(p, allow_pickle=False)
        if A.ndim != 2 or A.shape[1] != 17:
            raise InvalidInputError(f"{where}: a GraspGroup array is (N, 17), got {A.shape}")
        T = np.tile(np.eye(4), (len(A), 1, 1))
        T[:, :3, :3] = A[:, 4:13].reshape(-1, 3, 3)
        T[:, :3, 3] = A[:, 13:16]
        if object_pose is not None:
            Po = np.asarray(object_pose, dtype=np.float64)
            if Po.shape != (4, 4):
                raise InvalidInputError(f"object_pose must be 4 x 4, got {Po.shape}")
            T = np.linalg.inv(Po)[None] @ T
        widths = A[:, 1].astype(np.float64)
        labels = A[:, 0].astype(np.float64)
        extra = {"height": A[:, 2].tolist(), "depth": A[:, 3].tolist(), "object_id": A[:, 16].tolist()}
    elif fmt == "multigrippergrasp":
        d = _json(p, where)
        if int(d.get("EF_axis", 3)) != 3:
            raise InvalidInputError(f"{where}: EF_axis {d.get('EF_axis')}: polydactyl reads grippers that "
                                    "approach along their z axis (EF_axis 3)")
        try:
            T = _pose7(d["pose"])
        except (KeyError, ValueError) as exc:
            raise InvalidInputError(f"{where}: 'pose' must be a list of [x, y, z, qw, qx, qy, qz] ({exc})") \
                from None
        res = d.get("result")
        labels = np.array([np.nan if x is None else float(x) for x in res]) if res is not None \
            else np.full(len(T), np.nan)
        widths = np.full(len(T), np.nan)
        extra = {"dofs": d.get("dofs"), "object_ID": d.get("object_ID"), "gripper": d.get("gripper")}
        obj_file = d.get("object_ID")
    else:  # polydactyl
        d = _json(p, where)
        try:
            T = np.asarray([q["pose"] for q in d["poses"]], dtype=np.float64).reshape(-1, 4, 4)
            widths = np.asarray([q.get("opening", q.get("width", np.nan)) for q in d["poses"]], dtype=float)
            labels = np.asarray([q.get("label", np.nan) for q in d["poses"]], dtype=float)
        except (KeyError, TypeError) as exc:
            raise InvalidInputError(f"{where}: not a polydactyl poses document ({exc!r})") from None
        obj_file = d.get("object")
    T = _frames(T, where)
    if len(labels) != len(T):
        raise InvalidInputError(f"{where}: {len(T)} grasps but {len(labels)} labels")
    return JawGrasps(T @ M, widths, labels, gripper, obj_file, scale, extra)


def _json(p: Path, where: str) -> dict[str, Any]:
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"{where}: not JSON ({exc})") from None
    if not isinstance(d, dict):
        raise InvalidInputError(f"{where}: expected a JSON object")
    return d


_DGN_T = ("WRJTx", "WRJTy", "WRJTz")
_DGN_R = ("WRJRx", "WRJRy", "WRJRz")


def _read_hand(p: Path, fmt: str, where: str, joint_names: list[str] | None) -> HandGrasps:
    if fmt == "polydactyl-hand":
        gs = _json(p, where).get("grasps")
        if not isinstance(gs, list) or not gs:
            raise InvalidInputError(f"{where}: no grasps (write one with polydactyl grasp OBJECT --hand NAME "
                                    "--json)")
        try:
            names = list(gs[0]["joints"])
            palms = np.array([g["palm_pose"] for g in gs], dtype=np.float64)
            stages = {s: np.array([[g[key][n] for n in names] for g in gs], dtype=np.float64)
                      for s, key in (("pregrasp", "pregrasp"), ("grasp", "joints"), ("squeeze", "squeeze"))
                      if all(key in g for g in gs)}
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidInputError(f"{where}: not a polydactyl hand-grasp document ({exc!r})") from None
        if palms.shape != (len(gs), 4, 4):
            raise InvalidInputError(f"{where}: every palm_pose must be 4 x 4")
        return HandGrasps(palms, stages["grasp"], names, stages)
    data = np.load(p, allow_pickle=True)
    if fmt == "dexgraspnet":
        items = list(data) if data.ndim else [data.item()]
        if not items:
            raise InvalidInputError(f"{where}: no grasps")
        try:
            names = [k for k in items[0]["qpos"] if k not in _DGN_T + _DGN_R]
            palms = np.tile(np.eye(4), (len(items), 1, 1))
            J = np.empty((len(items), len(names)))
            for i, it in enumerate(items):
                q = it["qpos"]
                palms[i, :3, 3] = [q[k] for k in _DGN_T]
                palms[i, :3, :3] = euler_sxyz_to_matrix([q[k] for k in _DGN_R])
                J[i] = [q[k] for k in names]
            scale = float(items[0].get("scale", 1.0))
        except (KeyError, TypeError, AttributeError) as exc:
            raise InvalidInputError(f"{where}: not a DexGraspNet file ({exc!r})") from None
        return HandGrasps(palms, J, names, {"grasp": J}, None, scale)
    d = data.item() if data.ndim == 0 else None
    if not isinstance(d, dict):
        raise InvalidInputError(f"{where}: a DexGraspBench file holds one dict")
    try:
        obj = _pose7(d["obj_pose"])[0]
        stages = {s: np.atleast_2d(np.asarray(d[f"{s}_qpos"], dtype=np.float64))
                  for s in ("pregrasp", "grasp", "squeeze") if f"{s}_qpos" in d}
        g = stages["grasp"]
    except (KeyError, ValueError) as exc:
        raise InvalidInputError(f"{where}: not a DexGraspBench file ({exc!r})") from None
    palms = np.linalg.inv(obj)[None] @ _pose7(g[:, :7])
    if joint_names is not None and len(joint_names) != g.shape[1] - 7:
        raise InvalidInputError(f"{where}: {g.shape[1] - 7} joints but {len(joint_names)} joint names")
    return HandGrasps(palms, g[:, 7:], joint_names, {s: v[:, 7:] for s, v in stages.items()},
                      str(d.get("obj_path")) if d.get("obj_path") is not None else None,
                      float(np.asarray(d.get("obj_scale", 1.0)).ravel()[0]))


# ------------------------------------------------------------------------------------------ writing


def write_grasps(grasps: JawGrasps | HandGrasps, path: str | Path, fmt: str) -> None:
    """Write grasps (polydactyl's frame) as a file of a registered format (atomically)."""
    from .io import atomic_write_text

    conv = _convention(fmt)
    p = Path(path)
    if conv.kind == "hand":
        if not isinstance(grasps, HandGrasps):
            raise InvalidInputError(f"{fmt} holds hand configurations; these are parallel-jaw poses")
        _write_hand(grasps, p, fmt)
        return
    if not isinstance(grasps, JawGrasps):
        raise InvalidInputError(f"{fmt} holds parallel-jaw poses; these are hand configurations")
    T = grasps.poses @ np.linalg.inv(conv.to_tcp(_gripper_tcp(grasps.gripper)))[None]
    lab = grasps.labels
    if fmt == "acronym":
        if p.suffix.lower() not in (".h5", ".hdf5"):
            raise InvalidInputError(f"{p}: write ACRONYM grasps as .h5")
        h5 = _h5py()
        tmp = p.with_name(f".{p.name}.tmp")
        with h5.File(tmp, "w") as f:
            f["grasps/transforms"] = T
            # 1 or 0 as the source says; NaN where it says nothing (a grasp set with no labels)
            f["grasps/qualities/flex/object_in_gripper"] = np.asarray(lab, dtype=np.float64)
            f["object/file"] = grasps.object_file or ""
            f["object/scale"] = float(grasps.object_scale)
        tmp.replace(p)
        return
    if fmt == "graspnet":
        A = np.zeros((len(T), 17))
        A[:, 0] = lab  # NaN where the source has no label
        # GraspNet needs an opening: where the source has none, the gripper's full stroke
        from .grippers import load_gripper

        stroke = float(getattr(load_gripper(grasps.gripper), "max_opening", np.nan))
        A[:, 1] = np.where(np.isfinite(grasps.widths), grasps.widths, stroke)
        A[:, 2] = grasps.extra.get("height", 0.02) if np.ndim(grasps.extra.get("height", 0.02)) == 0 else \
            grasps.extra["height"]
        A[:, 3] = grasps.extra.get("depth", 0.02) if np.ndim(grasps.extra.get("depth", 0.02)) == 0 else \
            grasps.extra["depth"]
        A[:, 4:13] = T[:, :3, :3].reshape(-1, 9)
        A[:, 13:16] = T[:, :3, 3]
        A[:, 16] = grasps.extra.get("object_id", -1) if np.ndim(grasps.extra.get("object_id", -1)) == 0 else \
            grasps.extra["object_id"]
        tmp = p.with_name(f".{p.stem}.tmp.npy")
        np.save(tmp, A)
        tmp.replace(p)
        return
    if fmt == "graspgen":
        doc: dict[str, Any] = {"object": {"file": grasps.object_file or "", "scale": grasps.object_scale},
                               "grasps": {"transforms": T.tolist(),
                                          "object_in_gripper": [None if math.isnan(x) else bool(x > 0)
                                                                for x in lab]}}
    elif fmt == "multigrippergrasp":
        doc = {"gripper": grasps.gripper, "object_ID": grasps.object_file or "", "EF_axis": 3,
               "pose": _to_pose7(T).tolist(), "dofs": grasps.extra.get("dofs") or [[] for _ in range(len(T))]}
        if not np.all(np.isnan(lab)):
            doc["result"] = [None if math.isnan(x) else int(x > 0) for x in lab]
    else:  # polydactyl
        doc = {"gripper": grasps.gripper, "object": grasps.object_file,
               "frame": "gripper frame in the object frame: origin at the TCP, z approach, x closing",
               "poses": [{"pose": t.tolist(), **({} if math.isnan(w) else {"opening": float(w)}),
                          **({} if math.isnan(x) else {"label": float(x)})}
                         for t, w, x in zip(grasps.poses, grasps.widths, lab, strict=True)]}
    atomic_write_text(p, json.dumps(doc) + "\n")


def _write_hand(g: HandGrasps, p: Path, fmt: str) -> None:
    if fmt == "polydactyl-hand":
        from .io import write_json

        if g.joint_names is None:
            raise InvalidInputError("polydactyl's hand grasps name every joint: give joint_names (the source "
                                    "file has none)")
        stages = {"grasp": g.joints, **(g.stages or {})}
        docs = [{"palm_pose": g.palms[i].tolist(),
                 **{("joints" if s == "grasp" else s): dict(zip(g.joint_names, v[i].tolist(), strict=True))
                    for s, v in stages.items()}} for i in range(len(g))]
        write_json(p, {"grasps": docs})
        return
    tmp = p.with_name(f".{p.stem}.tmp.npy")
    if fmt == "dexgraspnet":
        if g.joint_names is None:
            raise InvalidInputError("DexGraspNet names every joint: give joint_names (the source file has "
                                    "none)")
        eul = matrix_to_euler_sxyz(g.palms[:, :3, :3])
        items = []
        for i in range(len(g)):
            q = {**dict(zip(_DGN_T, g.palms[i, :3, 3].tolist(), strict=True)),
                 **dict(zip(_DGN_R, eul[i].tolist(), strict=True)),
                 **dict(zip(g.joint_names, g.joints[i].tolist(), strict=True))}
            items.append({"scale": g.object_scale, "qpos": q})
        arr = np.empty(len(items), dtype=object)
        arr[:] = items
        np.save(tmp, arr, allow_pickle=True)
    else:
        root = _to_pose7(g.palms)
        d: dict[str, Any] = {"obj_path": g.object_file or "", "obj_scale": g.object_scale,
                             "obj_pose": np.array([0, 0, 0, 1.0, 0, 0, 0])}
        for s, J in (g.stages or {"grasp": g.joints}).items():
            d[f"{s}_qpos"] = np.concatenate([root, J], axis=1)
        np.save(tmp, np.array(d, dtype=object), allow_pickle=True)
    tmp.replace(p)


def convert(src: str | Path, dst: str | Path, from_fmt: str, to_fmt: str, *, gripper: str = "franka",
            object_pose: Any = None, joint_names: list[str] | None = None) -> int:
    """Read ``src`` in ``from_fmt`` and write ``dst`` in ``to_fmt``; returns the number of grasps."""
    a, b = _convention(from_fmt), _convention(to_fmt)
    if a.kind != b.kind:
        raise InvalidInputError(f"{from_fmt} holds {a.kind.replace('_', '-')} grasps and {to_fmt} "
                                f"{b.kind.replace('_', '-')} ones: a conversion needs the same kind")
    g = read_grasps(src, from_fmt, gripper=gripper, object_pose=object_pose, joint_names=joint_names)
    if isinstance(g, HandGrasps) and joint_names is not None and g.joint_names is None:
        g.joint_names = list(joint_names)
    write_grasps(g, dst, to_fmt)
    return len(g)


# ------------------------------------------------------------------------------------------ relabelling


def close_gripper(mesh: Any, poses: FloatArray, gripper: Any, openings: FloatArray, rays: int = 1
                  ) -> tuple[FloatArray, FloatArray, Any]:
    """Close a parallel-jaw gripper at each pose on the mesh: the pads stop at the first faces they meet.

    ``rays = 1`` (default): each pad's contact is where the line of action (the closing axis through the
    TCP) first meets the surface coming from that pad, with that face's inward normal. ``rays > 1`` casts a
    ``rays x rays`` grid across each pad and takes the nearest hit (the point a rigid pad touches first).

    Returns
    -------
    points, normals : (N, 2, 3) float
    hit : (N,) bool
        Both pads touch the object before meeting.
    """
    from .grippers.poses import _first_hits

    tri = np.ascontiguousarray(mesh._tri)
    inward = np.asarray(mesh.inward_normals, dtype=np.float64)
    N = len(poses)
    u = np.linspace(-0.5, 0.5, rays) if rays > 1 else np.zeros(1)
    grid = np.array([(a, b) for a in u for b in u])  # over the pad: y (width) and z (height)
    P = np.zeros((N, 2, 3))
    Nn = np.zeros((N, 2, 3))
    hit = np.ones(N, dtype=bool)
    for s, sign in enumerate((-1.0, 1.0)):
        R = poses[:, :3, :3]
        x = R[:, :, 0]
        start = poses[:, None, :3, 3] + (sign * 0.5 * openings)[:, None, None] * x[:, None] \
            + grid[None, :, 0, None] * gripper.pad_width * R[:, None, :, 1] \
            + grid[None, :, 1, None] * gripper.pad_height * R[:, None, :, 2]
        dirs = np.repeat(-sign * x[:, None], len(grid), axis=1)
        tmax = float(np.max(openings))
        face, dist = _first_hits(tri, np.ascontiguousarray(start.reshape(-1, 3)),
                                 np.ascontiguousarray(dirs.reshape(-1, 3)), tmax)
        face = face.reshape(N, len(grid))
        dist = dist.reshape(N, len(grid))
        dist = np.where(dist <= openings[:, None] * 1.0, dist, np.inf)  # a pad may cross the TCP plane
        j = np.argmin(dist, axis=1)
        ok = np.isfinite(dist[np.arange(N), j])
        hit &= ok
        d = np.where(ok, dist[np.arange(N), j], 0.0)
        # the pad's contact: the point of the first touching ray, on the closing line through that ray
        origin = start[np.arange(N), j]
        P[:, s] = origin - sign * d[:, None] * x
        f = face[np.arange(N), j]
        Nn[:, s] = np.where(ok[:, None], inward[np.maximum(f, 0)], 0.0)
    return P, Nn, hit


def relabel(grasps: JawGrasps | HandGrasps, obj: Any, *, mu: float = 0.5, physics: bool = False,
            margin: float = 0.01, hand: Any = None, contact_distance: float = 2e-3,
            penetration_tolerance: float = 1e-3) -> list[dict[str, Any]]:
    """Certify foreign grasps on their object (see the module): one record per grasp.

    Parallel-jaw records: ``pose`` (polydactyl's frame), ``contacts``, ``normals``, ``opening`` (the open
    width the pose is checked at: the file's width plus ``margin`` on each side, else the gripper's stroke),
    ``width`` (the contacts' distance), ``collides``, ``force_closure``, ``equilibrium``, ``epsilon``,
    ``label`` and ``reason`` (``collides``, ``no_equilibrium`` when a pad meets nothing, ``not_closure``,
    ``fails_physics`` with ``physics=True``), ``source_label``, ``index`` and ``certificate`` (the
    :class:`~polydactyl.ClosureResult` of the two contacts; None when a pad meets nothing).

    Hand configurations (:class:`HandGrasps`) need ``hand`` (a built-in name, an MJCF/URDF file or a
    :class:`~polydactyl.hands.Hand`). Their records: ``pose`` (the palm frame), ``q`` (joint values in the
    hand's order), ``contacts``, ``normals`` and ``links`` (one contact per link within
    ``contact_distance``), ``penetration`` (the deepest link, MuJoCo's distance), ``within_limits``,
    ``touches``, ``equilibrium``, ``force_closure``, ``epsilon`` (L1, pyramids of 8 edges, torques over the
    object's largest radius about its centroid, as :func:`~polydactyl.hands.hand_grasps`), ``reason``
    (``unreachable`` outside the joint limits, ``penetrates``, ``no_equilibrium``, ``not_closure``,
    ``fails_physics``), ``label``, ``index``, ``source_label`` (None) and ``certificate``.
    """
    from .closure import force_closure
    from .grippers import GripperSpec, load_gripper
    from .grippers.poses import _Collider, _two_finger_epsilon
    from .objects import Mesh, load

    if isinstance(grasps, HandGrasps):
        return _relabel_hand(grasps, obj, hand, mu=mu, physics=physics, contact_distance=contact_distance,
                             penetration_tolerance=penetration_tolerance)
    m = load(obj)
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"relabelling needs a 3D mesh, got {type(m).__name__}")
    g = load_gripper(grasps.gripper)
    if not isinstance(g, GripperSpec):
        raise InvalidInputError(f"{grasps.gripper} is not a parallel-jaw gripper")
    T = grasps.poses
    widths = grasps.widths
    opening = np.where(np.isfinite(widths), np.minimum(widths + 2 * margin, g.max_opening), g.max_opening)
    P, N, hit = close_gripper(m, T, g, opening)
    col = _Collider(m.vertices, m.faces)
    rho = float(m.largest_radius)
    torsion = 0.01 * rho
    eps = np.zeros(len(T))
    closure = np.zeros(len(T), dtype=bool)
    equil = np.zeros(len(T), dtype=bool)
    good = np.flatnonzero(hit & (np.linalg.norm(P[:, 0] - P[:, 1], axis=1) > 1e-9 * rho))
    certificate: list[Any] = [None] * len(T)
    if len(good):
        c = force_closure(P[good], N[good], mu, model="soft", torsion=torsion, cone="pyramid:8",
                          torque_reference=m.centroid, torque_scale=rho)
        closure[good] = np.atleast_1d(c.closure)
        equil[good] = np.atleast_1d(c.equilibrium)
        eps[good] = _two_finger_epsilon(m, P[good], N[good], mu, torsion)
        for j, gi in enumerate(good.tolist()):
            certificate[gi] = c[j]
    out = []
    for i in range(len(T)):
        R = T[i, :3, :3]
        boxes = g.boxes(float(opening[i]))
        collides = any(col.box_hits(R, T[i, :3, 3] + R @ b[1], b[2]) for b in boxes)
        reason = None
        if collides:
            reason = "collides"
        elif not equil[i]:
            reason = "no_equilibrium"
        elif not closure[i]:
            reason = "not_closure"
        rec = {"index": i, "pose": T[i], "contacts": P[i], "normals": N[i], "opening": float(opening[i]),
               "width": float(np.linalg.norm(P[i, 0] - P[i, 1])) if hit[i] else None, "collides": collides,
               "touches": bool(hit[i]), "equilibrium": bool(equil[i]), "force_closure": bool(closure[i]),
               "epsilon": float(eps[i]), "torsion": torsion, "reason": reason,
               "certificate": certificate[i],
               "source_label": None if math.isnan(grasps.labels[i]) else float(grasps.labels[i])}
        out.append(rec)
    if physics:
        from .physics import shake_test

        for rec in out:
            if rec["reason"] is None:
                from .grippers.poses import GripperPose

                pose = GripperPose(rec["pose"], rec["width"], rec["opening"], rec["contacts"], rec["normals"],
                                   np.zeros(2, dtype=np.int64), rec["epsilon"], 0.0, 0.0, 0.0)
                if not shake_test(m, pose, g, mu=mu).held:
                    rec["reason"] = "fails_physics"
    for rec in out:
        rec["label"] = "positive" if rec["reason"] is None else "negative"
    return out


def _hand_joint_values(grasps: HandGrasps, h: Any, stage: str | None = None) -> FloatArray:
    """Each configuration's joint values in the hand's own order (by name when the file names them)."""
    J = grasps.joints if stage is None else grasps.stages[stage]
    if grasps.joint_names is None:
        if J.shape[1] != h.n_joints:
            raise InvalidInputError(
                f"the grasps have {J.shape[1]} joint values but {h.name} has {h.n_joints} joints "
                f"({', '.join(h.joint_names)}): is the file for another hand? (give joint_names when "
                "reading)")
        return np.array([h._check_q(q) for q in J])
    return np.array([h._check_q(dict(zip(grasps.joint_names, q.tolist(), strict=True))) for q in J])


def _relabel_hand(grasps: HandGrasps, obj: Any, hand: Any, *, mu: float, physics: bool,
                  contact_distance: float, penetration_tolerance: float) -> list[dict[str, Any]]:
    """Certify foreign hand configurations (see :func:`relabel` and the module)."""
    from .closure import force_closure
    from .hands import load_hand
    from .hands.grasps import _Geometry
    from .objects import Mesh, load
    from .quality import epsilon as eps_of

    if hand is None:
        raise InvalidInputError("relabelling hand configurations needs the hand they are for: hand='shadow' "
                                "(a built-in name), an MJCF/URDF file or a Hand (CLI: --hand)")
    for name, val in (("contact_distance", contact_distance),
                      ("penetration_tolerance", penetration_tolerance)):
        if isinstance(val, bool) or not (isinstance(val, int | float) and math.isfinite(val) and val >= 0):
            raise InvalidInputError(f"{name} must be a distance >= 0 (object units), got {val!r}")
    h = load_hand(hand)
    m = load(obj)
    if not isinstance(m, Mesh):
        raise InvalidInputError(f"relabelling needs a 3D mesh, got {type(m).__name__}")
    Q = _hand_joint_values(grasps, h)
    stages = {}
    if physics:
        missing = [s for s in ("pregrasp", "squeeze") if s not in grasps.stages]
        if missing:
            raise InvalidInputError(
                f"physics=True replays the pregrasp, grasp and squeeze targets; these grasps have no "
                f"{' or '.join(missing)} targets (DexGraspBench files carry them, DexGraspNet's do not)")
        stages = {s: _hand_joint_values(grasps, h, s) for s in ("pregrasp", "squeeze")}
    geo = _Geometry(h, m)
    rho = float(m.largest_radius)
    c0 = np.asarray(m.centroid, dtype=np.float64)
    out = []
    for i in range(len(grasps)):
        q, pose = Q[i], np.asarray(grasps.palms[i], dtype=np.float64)
        links, near, pen = _hand_touches(geo, q, pose, contact_distance)
        P = np.zeros((0, 3))
        N = np.zeros((0, 3))
        if len(near):
            closest, _, tri = geo.tm.nearest.on_surface(near)
            P = np.asarray(closest, dtype=np.float64)
            N = -np.asarray(geo.tm.face_normals[np.asarray(tri)], dtype=np.float64)
            # two links on one spot are one contact
            keep = [j for j in range(len(P)) if all(np.linalg.norm(P[j] - P[k]) > 1e-9 * rho or
                                                     np.abs(N[j] - N[k]).max() > 1e-9 for k in range(j))]
            P, N, links = P[keep], N[keep], [links[j] for j in keep]
        within = h.within_limits(q, tol=1e-6)
        cert = None
        closure = equilibrium = False
        eps = 0.0
        if len(P) >= 2:
            cert = force_closure(P, N, mu, torque_reference=c0, torque_scale=rho)
            closure, equilibrium = bool(cert.closure), bool(cert.equilibrium)
            if closure:
                eps = float(eps_of(P, N, mu, torque_reference=c0, torque_scale=rho).value)
        reason = None
        if not within:
            reason = "unreachable"
        elif pen > penetration_tolerance:
            reason = "penetrates"
        elif not equilibrium:
            reason = "no_equilibrium"
        elif not closure:
            reason = "not_closure"
        if reason is None and physics:
            from .physics import verify_hand

            doc = {"palm_pose": pose, "joints": q, "pregrasp": stages["pregrasp"][i],
                   "squeeze": stages["squeeze"][i]}
            if not verify_hand(m, doc, h, mu=mu).holds:
                reason = "fails_physics"
        out.append({"index": i, "pose": pose, "q": q, "contacts": P, "normals": N, "links": links,
                    "penetration": pen, "within_limits": within, "touches": len(P) > 0,
                    "equilibrium": equilibrium, "force_closure": closure, "epsilon": eps, "reason": reason,
                    "label": "positive" if reason is None else "negative", "source_label": None,
                    "certificate": cert})
    return out


def _hand_touches(geo: Any, q: FloatArray, pose: FloatArray, distance: float
                  ) -> tuple[list[str], FloatArray, float]:
    """The links within ``distance`` of the object, each one's nearest object point, and the penetration.

    MuJoCo's distance (``mj_geomDistance``) between each link's collision geoms and the object's convex
    pieces, the geometry the simulation collides; pairs whose bounding spheres are farther apart are skipped.
    """
    mujoco = geo.mujoco
    m, d, obj = geo._scene_model()
    d.qpos[:] = geo.hand.qpos(q, pose)
    mujoco.mj_fwdPosition(m, d)
    hand_geoms = [g for g in range(m.ngeom) if g not in obj and (m.geom_contype[g] or m.geom_conaffinity[g])]
    best: dict[int, tuple[float, FloatArray]] = {}
    fromto = np.zeros(6)
    pen = 0.0
    for g in hand_geoms:
        for o in obj:
            gap = np.linalg.norm(d.geom_xpos[g] - d.geom_xpos[o]) - m.geom_rbound[g] - m.geom_rbound[o]
            if m.geom_rbound[g] > 0 and m.geom_rbound[o] > 0 and gap > distance:
                continue
            dist = float(mujoco.mj_geomDistance(m, d, g, o, distance, fromto))
            if dist >= distance:
                continue
            pen = max(pen, -dist)
            b = int(m.geom_bodyid[g])
            if b not in best or dist < best[b][0]:
                best[b] = (dist, fromto[3:].copy())
    bodies = sorted(best)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or str(b) for b in bodies]
    near = np.array([best[b][1] for b in bodies]) if bodies else np.zeros((0, 3))
    return names, near, pen
