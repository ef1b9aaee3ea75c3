import json

import numpy as np
import pytest

import polydactyl as pd
from polydactyl.cli import main
from polydactyl.errors import InvalidInputError


@pytest.mark.parametrize("spec,k", [("ellipse:2,1", 3), ("rectangle:2,1", 2), ("box:2,1,0.5", 3),
                                    ("ellipsoid:3,2,1", 4)])
def test_plan_returns_certified_ranked_grasps(spec, k):
    obj = pd.load(spec)
    res = pd.plan(obj, k, 0.5, budget=0.6, top=3, pool=1500)
    assert 1 <= len(res.grasps) <= 3
    eps = [g.epsilon for g in res.grasps]
    assert eps == sorted(eps, reverse=True) and eps[0] > 0
    for g in res.grasps:
        assert g.points.shape == (k, obj.dimension)
        assert g.certificate.closure
        # the recorded epsilon is the API's value in the object frame
        e = pd.epsilon(g.points, g.normals, 0.5, torque_reference=obj.centroid,
                       torque_scale=obj.largest_radius)
        assert e.value == pytest.approx(g.epsilon, rel=1e-12)
    # the best improved on the first candidate found (refinement works)
    assert res.history[-1][1] >= res.history[0][1]
    d = res.to_dict()
    assert d["results"][0]["epsilon"] == pytest.approx(eps[0]) and d["fingers"] == k


def test_refinement_beats_its_candidates_on_an_ellipse():
    # on the ellipse the best 3-finger L1 epsilon is found by refinement, not by the first random candidates
    res = pd.plan("ellipse:2,1", 3, 0.5, budget=1.0, pool=2000, seed=3)
    assert res.history[-1][1] > res.history[0][1]
    # the local optimum is at least as good as every candidate of a random search of the same pool size
    obj = pd.load("ellipse:2,1")
    rng = np.random.default_rng(0)
    P, N = obj.sample_boundary(2000, seed=rng)
    idx = rng.integers(0, 2000, size=(3000, 3))
    idx = idx[(idx[:, 0] != idx[:, 1]) & (idx[:, 1] != idx[:, 2]) & (idx[:, 0] != idx[:, 2])]
    rnd = pd.epsilon(P[idx], N[idx], 0.5, torque_reference=obj.centroid, torque_scale=obj.largest_radius)
    assert res.best.epsilon >= 0.98 * float(np.max(rnd.value))


def test_plan_bad_input():
    with pytest.raises(InvalidInputError, match="never force closure in 3D"):
        pd.plan("cube", 2, 0.5)
    with pytest.raises(InvalidInputError, match="fingers"):
        pd.plan("ellipse:2,1", 6, 0.5)
    with pytest.raises(InvalidInputError, match="mu"):
        pd.plan("ellipse:2,1", 3, 0.0)
    with pytest.raises(InvalidInputError, match="budget"):
        pd.plan("ellipse:2,1", 3, 0.5, budget=-1)


def test_cli_plan_and_quality(tmp_path, capsys):
    png = tmp_path / "plan.png"
    assert main(["plan", "regular-polygon:5", "--fingers", "3", "--mu", "0.4", "--budget", "0.5",
                 "--top", "2", "--json", "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["results"]) >= 1 and png.stat().st_size > 0
    g = out["results"][0]
    assert g["force_closure"] and g["epsilon"] > 0
    path = tmp_path / "g.json"
    path.write_text(json.dumps(g))
    assert main(["quality", str(path), "--json", "--task", "1,0,0"]) == 0
    q = json.loads(capsys.readouterr().out)
    # the document fixes the planner's torque frame, so the epsilon is reproduced
    assert q["epsilon_l1"] == pytest.approx(g["epsilon"], rel=1e-9)
    assert q["epsilon_linf"] >= q["epsilon_l1"] and q["volume_l1"] > 0 and q["min_singular_value"] > 0
    assert q["resistance"]["value"] >= q["epsilon_l1"] - 1e-9
    assert main(["quality", str(path)]) == 0
    assert "epsilon_l1" in capsys.readouterr().out
    assert main(["plan", "cube", "--fingers", "2"]) == 2
    assert "never force closure" in capsys.readouterr().err


def test_cli_quality_not_closure(tmp_path, capsys):
    doc = {"dimension": 2, "mu": 0.0, "contacts": [{"point": [1, 0], "normal": [-1, 0]},
                                                   {"point": [-1, 0], "normal": [1, 0]}]}
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc))
    assert main(["quality", str(path), "--json"]) == 0
    q = json.loads(capsys.readouterr().out)
    assert q["epsilon_l1"] == 0.0 and not q["force_closure"] and "span" in q["reason"]
