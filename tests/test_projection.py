"""Polytope projection (outer cuts and inner hull) against brute force, against each other, against cdd."""

from itertools import combinations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import polydactyl as pd
from conftest import random_rotation
from polydactyl.errors import InvalidInputError
from polydactyl.objects import load
from polydactyl.polytope import project_polytope
from polydactyl.regions import force_closure_regions, region_polytope


def _random_polytope(n, m, seed):
    rng = np.random.default_rng(seed)
    while True:
        A = rng.normal(size=(m, n))
        A /= np.linalg.norm(A, axis=1, keepdims=True)
        b = np.ones(m)
        if all(linprog(c, A_ub=A, b_ub=b, bounds=[(None, None)] * n, method="highs").status == 0
               for c in np.vstack([np.eye(n), -np.eye(n)])):
            return A, b


def _brute_force(A, b, d):
    m, n = A.shape
    V = []
    for S in combinations(range(m), n):  # every vertex of the polytope, projected
        M = A[list(S)]
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        y = np.linalg.solve(M, b[list(S)])
        if np.all(A @ y <= b + 1e-9):
            V.append(y[:d])
    return np.array(V)


def _same_points(P, Q, tol=1e-6):
    if len(P) != len(Q):
        return False
    D = np.abs(P[:, None, :] - Q[None, :, :]).max(axis=2)
    return bool(np.all(D.min(axis=1) < tol) and np.all(D.min(axis=0) < tol))


def _lifted_has(A, b, keep, z):
    """Is z in the projection? (one LP over the eliminated coordinates)"""
    el = np.setdiff1d(np.arange(A.shape[1]), keep)
    return linprog(np.zeros(len(el)), A_ub=A[:, el], b_ub=b - A[:, keep] @ z + 1e-9,
                   bounds=[(None, None)] * len(el), method="highs").status == 0


@pytest.mark.slow
@pytest.mark.parametrize("method", ["outer", "inner"])
@pytest.mark.parametrize("n,d,m", [(4, 2, 20), (5, 3, 30), (6, 4, 24)])
def test_projection_against_brute_force_vertex_enumeration(method, n, d, m):
    A, b = _random_polytope(n, m, n * 100 + d)
    pr = project_polytope(A, b, range(d), method=method)
    V = _brute_force(A, b, d)
    H = ConvexHull(V)
    assert _same_points(pr.vertices, V[H.vertices])
    assert (pr.A @ V.T - pr.b[:, None]).max() < 1e-7  # the H-rep contains every projected vertex
    assert ConvexHull(pr.vertices).volume == pytest.approx(H.volume, rel=1e-9)
    # every facet is tight on at least d of the vertices (no redundant rows)
    tight = np.abs(pr.A @ pr.vertices.T - pr.b[:, None]) < 1e-7
    assert np.all(tight.sum(axis=1) >= d)
    assert pr.method == method
    if method == "inner":  # output-sensitive: LPs about the size of the output
        assert pr.lps <= 3 * (len(pr.A) + len(pr.vertices)) + 3 * d


@pytest.mark.parametrize("n,d,m", [(5, 3, 28), (6, 4, 24), (7, 3, 30)])
def test_outer_and_inner_agree_facet_for_facet(n, d, m):
    A, b = _random_polytope(n, m, 7 * n + m)
    po = project_polytope(A, b, range(d), method="outer")
    pi = project_polytope(A, b, range(d), method="inner")
    assert _same_points(po.vertices, pi.vertices)
    assert _same_points(np.c_[po.A, po.b], np.c_[pi.A, pi.b], 1e-6)


def test_five_dimensional_output_against_brute_force():
    A, b = _random_polytope(7, 18, 3)
    pr = project_polytope(A, b, range(5))
    V = _brute_force(A, b, 5)
    H = ConvexHull(V)
    assert _same_points(pr.vertices, V[H.vertices])
    assert ConvexHull(pr.vertices).volume == pytest.approx(H.volume, rel=1e-8)
    # facets: the hull's (merged) facets, one for one
    eq = np.unique(np.round(H.equations, 8), axis=0)
    assert _same_points(np.c_[pr.A, pr.b], np.c_[eq[:, :-1], -eq[:, -1]], 1e-6)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), scale=st.floats(0.01, 100.0))
def test_projection_is_equivariant_under_rigid_motion_scaling_and_row_order(seed, scale):
    """Project Q-rotated, scaled, shifted and row-permuted copies: the vertices move with them."""
    rng = np.random.default_rng(seed)
    A, b = _random_polytope(5, 22, seed)
    pr = project_polytope(A, b, range(3))
    Q = random_rotation(rng, 3)  # z' = s Q z + t in the kept coordinates, the eliminated ones untouched
    t = rng.normal(size=3)
    A2 = A.copy()
    A2[:, :3] = A[:, :3] @ Q.T / scale
    b2 = b + A2[:, :3] @ t
    perm = rng.permutation(len(A))
    rows = rng.uniform(0.1, 10.0, size=len(A))[:, None]
    pr2 = project_polytope(A2[perm] * rows, b2[perm] * rows[:, 0], range(3))
    assert _same_points(pr2.vertices, scale * pr.vertices @ Q.T + t, 1e-6 * max(scale, 1.0))
    assert len(pr2.A) == len(pr.A)


def test_four_finger_region_projection_is_the_region():
    """The tetrahedron's eight-parameter region: every vertex has a focus, every facet is tight, random
    points of it are force closure, and the maximal box lies inside it."""
    mesh = load("tetrahedron:1")
    reg = force_closure_regions(mesh, mu=0.2, top=1, pyramid=4).results[0]
    A, b = region_polytope(mesh, reg.facets, 0.2, pyramid=4)
    keep = np.arange(3, 11)
    pr = project_polytope(A, b, keep)
    assert pr.vertices.shape[1] == 8 and len(pr.vertices) >= 9
    for z in pr.vertices:
        assert _lifted_has(A, b, keep, z)
    for a, beta in zip(pr.A, pr.b, strict=True):  # each facet is the support value of the lifted polytope
        c = np.zeros(11)
        c[keep] = a
        assert -linprog(-c, A_ub=A, b_ub=b, bounds=[(None, None)] * 11, method="highs").fun == \
            pytest.approx(beta, abs=1e-7)
    F = [mesh.facets[i] for i in reg.facets]
    rng = np.random.default_rng(1)
    W = rng.dirichlet(np.full(len(pr.vertices), 0.3), size=300) @ pr.vertices
    pts = np.stack([np.array([F[i].to_world(w[2 * i : 2 * i + 2]) for i in range(4)]) for w in W])
    assert np.all(pd.force_closure(pts, np.broadcast_to(reg.normals, pts.shape), 0.2).closure)
    # the box (its eight-dimensional corners) is inside the H-representation
    corners = np.array([np.where(np.array(bits).reshape(4, 2), reg.box_hi, reg.box_lo).ravel()
                        for bits in np.ndindex(*(2,) * 8)])
    assert (pr.A @ corners.T - pr.b[:, None]).max() < 1e-7
    assert np.all(pr.contains(corners, tol=1e-7)) and pr.contains(W[0])
    far = pr.vertices.mean(axis=0) + 10.0
    assert not pr.contains(far)  # and a point far off is not in it (no focus either)
    assert not _lifted_has(A, b, keep, far)
    with pytest.raises(InvalidInputError, match="8 coordinates"):
        pr.contains(np.zeros(3))


def test_against_cdd():
    """cdd (pycddlib) as the reference: Fourier-Motzkin block elimination, redundancy removal, H to V."""
    cdd = pytest.importorskip("cdd")
    cases = [(_random_polytope(6, 24, 11), range(4))]
    mesh = load("tetrahedron:1")
    reg = force_closure_regions(mesh, mu=0.2, top=1, pyramid=4).results[0]
    cases.append((region_polytope(mesh, reg.facets, 0.2, pyramid=4), range(3, 11)))
    for (A, b), keep in cases:
        keep = np.asarray(keep)
        pr = project_polytope(A, b, keep)
        M = cdd.matrix_from_array(np.hstack([b[:, None], -A]))
        M.rep_type = cdd.RepType.INEQUALITY
        elim = {int(j) + 1 for j in np.setdiff1d(np.arange(A.shape[1]), keep)}
        R = cdd.block_elimination(M, elim)
        cdd.matrix_redundancy_remove(R)
        H = np.array(R.array)
        H = H[:, [0, *sorted(set(range(1, A.shape[1] + 1)) - elim)]] if H.shape[1] > len(keep) + 1 else H
        nr = np.linalg.norm(H[:, 1:], axis=1)
        assert _same_points(np.c_[pr.A, pr.b], np.c_[-H[:, 1:], H[:, 0]] / nr[:, None], 1e-6)
        G = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(R)).array)
        assert np.all(G[:, 0] == 1)  # a polytope: vertices only
        assert _same_points(pr.vertices, G[:, 1:], 1e-6)


def test_projection_bad_input():
    A, b = _random_polytope(4, 20, 0)
    with pytest.raises(InvalidInputError, match="keep"):
        project_polytope(A, b, [0, 0])
    with pytest.raises(InvalidInputError, match="keep"):
        project_polytope(A, b, [5])
    with pytest.raises(InvalidInputError, match="method"):
        project_polytope(A, b, [0, 1], method="cdd")
    with pytest.raises(InvalidInputError, match="at most 16"):
        project_polytope(np.vstack([np.eye(17), -np.eye(17)]), np.ones(34), range(17))
    with pytest.raises(InvalidInputError, match="zero row"):
        project_polytope(np.vstack([A, np.zeros(4)]), np.r_[b, 1.0], [0, 1])
    with pytest.raises(InvalidInputError, match="finite"):
        project_polytope(A, np.r_[b[:-1], np.nan], [0, 1])
    for method in ("outer", "inner"):
        with pytest.raises(InvalidInputError, match="unbounded"):
            project_polytope(A[:3], b[:3], [0, 1], method=method)
        with pytest.raises(InvalidInputError, match="empty"):
            project_polytope(np.vstack([A, [1, 0, 0, 0], [-1, 0, 0, 0]]), np.r_[b, -1.0, -1.0], [0, 1],
                             method=method)
    # a flat polytope (x_0 = 0.1 as two inequalities): lower-dimensional projection onto (x_0, x_1)
    flat = (np.vstack([A, [1, 0, 0, 0], [-1, 0, 0, 0]]), np.r_[b, 0.1, -0.1])
    with pytest.raises(InvalidInputError, match="no interior"):
        project_polytope(*flat, [0, 1], method="outer")
    with pytest.raises(InvalidInputError, match="full-dimensional"):
        project_polytope(*flat, [0, 1], method="inner")
    # flat in an eliminated coordinate: the projection is fine but the outer method needs an interior
    with pytest.raises(InvalidInputError, match="interior"):
        project_polytope(np.vstack([A, [0, 0, 0, 1], [0, 0, 0, -1]]), np.r_[b, 0.1, -0.1], [0, 1],
                         method="outer")


def test_degenerate_polytopes_have_their_known_projections():
    """Highly degenerate inputs (many inequalities through each vertex): closed-form answers."""
    from itertools import product

    cross = np.array(list(product((1.0, -1.0), repeat=5)))  # the 5-D cross-polytope -> the octahedron
    pr = project_polytope(cross, np.ones(len(cross)), range(3))
    assert (len(pr.A), len(pr.vertices)) == (8, 6)
    assert _same_points(pr.vertices, np.vstack([np.eye(3), -np.eye(3)]))
    ang = np.arange(6) * np.pi / 3
    hexa = np.c_[np.cos(ang), np.sin(ang)]
    A = np.zeros((12, 4))
    A[:6, :2] = hexa
    A[6:, 2:] = hexa
    pr = project_polytope(A, np.ones(12), range(4))  # hexagon x hexagon, nothing eliminated
    assert (len(pr.A), len(pr.vertices)) == (12, 36)
    pr = project_polytope(A, np.ones(12), [0, 2, 3])  # onto a hexagonal prism
    assert (len(pr.A), len(pr.vertices)) == (8, 12)
    # the product in general position (a rotation of R^4), projected onto 3: qhull of its 36 vertices
    Q = random_rotation(np.random.default_rng(0), 4)
    pr = project_polytope(A @ Q.T, np.ones(12), range(3))
    P = np.c_[np.cos(ang + np.pi / 6), np.sin(ang + np.pi / 6)] / np.cos(np.pi / 6)
    pts = np.array([np.r_[P[i], P[j]] for i in range(6) for j in range(6)]) @ Q.T
    H = ConvexHull(pts[:, :3])
    assert _same_points(pr.vertices, pts[H.vertices, :3])
