"""Exact antipodal face pairs of a 100k-face mesh vs a Dex-Net-style antipodal ray sampler, at equal time.

Ours: :func:`polydactyl.synthesis.antipodal.antipodal_face_pairs` (every face pair with a chord inside both
friction cones, exact). The sampler (Dex-Net's antipodal grasp sampler): a uniform surface point p on face i,
a direction d uniform in the friction cone at p, a ray cast through the mesh by pybullet's BVH ray tester to
the exit point q on face j, accepted if -d lies in the cone at q. Coverage: the fraction of the true pairs the
sampler has hit when given the time the exact method took (and 5x that).
Run: ``python benchmarks/antipodal_face_pairs.py``; writes ``results/antipodal_face_pairs.json``.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

import polydactyl as pd
from polydactyl.io import write_json
from polydactyl.synthesis.antipodal import antipodal_face_pairs

RESULTS = Path(__file__).parent / "results"


class Sampler:
    def __init__(self, mesh, mu, seed=0):
        import pybullet as pb

        self.pb = pb
        self.cid = pb.connect(pb.DIRECT)
        import tempfile

        import trimesh

        # through a file: the in-memory vertex list overflows pybullet's command buffer on big meshes
        self._dir = tempfile.TemporaryDirectory()
        path = os.path.join(self._dir.name, "mesh.obj")
        trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).export(path)
        shape = pb.createCollisionShape(pb.GEOM_MESH, fileName=path, flags=pb.GEOM_FORCE_CONCAVE_TRIMESH,
                                        physicsClientId=self.cid)
        pb.createMultiBody(0, shape, physicsClientId=self.cid)
        self.m = mesh
        self.N = mesh.inward_normals
        self.tree = cKDTree(mesh._tri.mean(axis=1))
        self.theta = np.arctan(mu)
        self.rng = np.random.default_rng(seed)
        self.L = 4 * mesh.largest_radius

    def batch(self, n):
        rng = self.rng
        p, _ = self.m.sample_boundary(n, seed=rng)
        _, fi = self.tree.query(p, k=1)
        fi = self._face_of(p, fi)
        nrm = self.N[fi]
        # uniform direction in the cone about the inward normal
        a = rng.uniform(0, 2 * np.pi, n)
        ct = rng.uniform(np.cos(self.theta), 1.0, n)
        st = np.sqrt(1 - ct**2)
        t1 = np.cross(nrm, np.where(np.abs(nrm[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
        t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
        t2 = np.cross(nrm, t1)
        d = ct[:, None] * nrm + st[:, None] * (np.cos(a)[:, None] * t1 + np.sin(a)[:, None] * t2)
        start = p + 1e-7 * self.L * d
        end = p + self.L * d
        res = self.pb.rayTestBatch(start.tolist(), end.tolist(), physicsClientId=self.cid)
        hit = np.array([r[0] >= 0 for r in res])
        q = np.array([r[3] for r in res])
        out = []
        if hit.any():
            _, fj = self.tree.query(q[hit], k=1)
            fj = self._face_of(q[hit], fj)
            ok = -np.einsum("ij,ij->i", d[hit], self.N[fj]) >= np.cos(self.theta)
            for i, j in zip(fi[hit][ok], fj[ok], strict=True):
                out.append((min(i, j), max(i, j)))
        return out

    def _face_of(self, pts, guess):
        """The face of each point: among the 8 nearest centroids, the nearest face plane."""
        _, cand = self.tree.query(pts, k=8)
        T = self.m._tri
        best = np.empty(len(pts), dtype=np.int64)
        for r in range(len(pts)):
            c = cand[r]
            nrm = self.N[c]
            dist = np.abs(np.einsum("ij,ij->i", pts[r] - T[c, 0], nrm))
            best[r] = c[int(np.argmin(dist))]
        return best


def run(mesh, mu):
    antipodal_face_pairs(pd.load("ellipsoid:3,2,1").to_mesh(1), mu)  # compile
    t = time.perf_counter()
    fp = antipodal_face_pairs(mesh, mu, cap=50_000_000)
    t_exact = time.perf_counter() - t
    true = set(zip(fp.faces[:, 0].tolist(), fp.faces[:, 1].tolist(), strict=True))
    s = Sampler(mesh, mu)
    row = {"object": mesh.name, "mu": mu, "faces": len(mesh.faces),
           "true_pairs": fp.total, "exact_seconds": t_exact, "exact_tests": fp.exact_tests}
    for factor in (1, 5):
        hits: set = set()
        rays = 0
        t = time.perf_counter()
        while time.perf_counter() - t < factor * t_exact:
            hits.update(s.batch(2000))
            rays += 2000
        bad = len(hits - true)
        row[f"sampler_{factor}x"] = {"rays": rays, "distinct_pairs_hit": len(hits),
                                     "coverage": len(hits & true) / max(fp.total, 1),
                                     "hits_not_in_exact_set": bad}
    return row


def main():
    e = pd.load("ellipsoid:3,2,1")
    # icosphere tessellations: near-uniform faces (a UV sphere crowds faces at its poles, which inflates the
    # pair count there)
    rows = []
    for sub, mu in ((6, 0.1), (6, 0.3), (7, 0.1)):
        rows.append(run(e.to_mesh(sub), mu))
        print(rows[-1], flush=True)
        out = {"benchmark": "antipodal_face_pairs", "machine": {"python": platform.python_version()},
               "rows": rows}
        RESULTS.mkdir(exist_ok=True)
        write_json(RESULTS / "antipodal_face_pairs.json", out)  # after every row: nothing finished is lost


if __name__ == "__main__":
    main()
