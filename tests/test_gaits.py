import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polydactyl.errors import InvalidInputError
from polydactyl.gaits import GaitRangeError, check, plan_gait
from polydactyl.objects import Ellipse

EX = Path(__file__).resolve().parents[1] / "examples" / "gaits"
SHAPES = ["ellipse:2,1", "superellipse:2,1,4", str(EX / "fourier_pebble.json")]


@pytest.mark.slow
@pytest.mark.parametrize("obj", SHAPES)
@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("fingers,style,rng", [(3, "three", 190), (4, "pairs", 100)])
def test_acceptance_720_degrees_both_ways(obj, sign, fingers, style, rng):
    g = plan_gait(obj, fingers=fingers, style=style, rotate=sign * math.radians(720), range=math.radians(rng),
                  mu=0.3)
    c = check(g)
    assert c.ok, c.errors[:3]
    assert c.total_rotation == pytest.approx(sign * 4 * math.pi, abs=1e-12)
    assert c.needed_range <= math.radians(rng)
    assert c.max_turn <= math.radians(1) + 1e-12 and c.max_free_step <= 0.01 + 1e-9
    # every pair of fingers touches together at some state, so the limit applies to every pair
    assert len(c.pair_windows) == fingers * (fingers - 1) // 2
    # the seed's estimates: about pi for three fingers, at most about pi/2 by pairs, plus the gap's slack
    if fingers == 3:
        assert math.pi - 0.05 <= c.needed_range <= math.pi + math.radians(4)
    else:
        assert c.needed_range <= math.pi / 2 + math.radians(4)


def test_cyclic_gait_and_its_range():
    g = plan_gait("ellipse:2,1", fingers=4, style="cyclic", rotate=math.radians(360), range=math.radians(180))
    c = check(g)
    assert c.ok
    # a quarter turn per round: every finger walks once round the object per full turn
    assert math.radians(90) < g.needed_range < math.radians(180)


@pytest.mark.slow
def test_range_too_small_names_the_smallest_that_works():
    g = plan_gait("ellipse:2,1", fingers=3, rotate=math.radians(400), range=math.radians(200))
    with pytest.raises(GaitRangeError, match="too small for the three gait .* at least") as e:
        plan_gait("ellipse:2,1", fingers=3, rotate=math.radians(400), range=math.radians(150))
    # the smallest over the gaps tried (a smaller gap needs a little less than the default one)
    assert math.pi - 1e-3 <= e.value.needed <= g.needed_range + 1e-12
    # and that range works
    ok = plan_gait("ellipse:2,1", fingers=3, rotate=math.radians(400), range=e.value.needed + 1e-6)
    assert check(ok).ok


@pytest.mark.slow
@given(st.floats(1.2, 3.0), st.floats(30, 800), st.sampled_from([1, -1]))
@settings(max_examples=6, deadline=None)
def test_three_finger_gait_needs_about_pi_on_any_ellipse(ratio, degrees, sign):
    # Proposition 4.2: a range of pi (plus the slack of "arbitrarily close" fingers) turns the object any
    # amount; the needed range is scale-invariant
    e = Ellipse(ratio, 1.0)
    g = plan_gait(e, fingers=3, rotate=sign * math.radians(degrees), range=math.radians(200))
    g2 = plan_gait(Ellipse(3 * ratio, 3.0), fingers=3, rotate=sign * math.radians(degrees),
                   range=math.radians(200))
    assert check(g).ok
    assert g.needed_range <= math.pi + math.radians(6)
    assert g2.needed_range == pytest.approx(g.needed_range, abs=1e-6)


@pytest.fixture(scope="module")
def doc():
    return plan_gait("ellipse:2,1", fingers=3, rotate=math.radians(200), range=math.radians(190)).to_dict()


def _broken(doc, edit):
    d = copy.deepcopy(doc)
    edit(d)
    return check(d)


def _contact_run(doc, finger):
    """Indices of two consecutive states where ``finger`` is in contact and the object turns."""
    S = doc["states"]
    for i in range(1, len(S)):
        if S[i]["fingers"][finger]["contact"] and S[i - 1]["fingers"][finger]["contact"] and \
                S[i]["angle"] != S[i - 1]["angle"]:
            return i
    raise AssertionError


def test_the_checker_passes_the_json_round_trip(doc):
    c = check(json.loads(json.dumps(doc)))
    assert c.ok and c.states == len(doc["states"])


def test_the_checker_catches_sliding(doc):
    i = _contact_run(doc, 0)

    def edit(d):
        for s in d["states"][i:]:
            s["fingers"][0]["s"] += 0.01  # the finger creeps along the boundary (points kept consistent)
        import numpy as np

        from polydactyl.objects import load
        c = load("ellipse:2,1")
        for s in d["states"][i:]:
            a = s["angle"]
            R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            if s["fingers"][0]["contact"]:
                s["fingers"][0]["point"] = (R @ c.point(s["fingers"][0]["s"])).tolist()
    c = _broken(doc, edit)
    assert not c.ok and any("slides" in e for e in c.errors)


def test_the_checker_catches_a_finger_off_the_object_and_lost_closure(doc):
    i = _contact_run(doc, 1)
    c = _broken(doc, lambda d: d["states"][i]["fingers"][1].__setitem__("point", [5.0, 5.0]))
    assert any(f"state {i}: finger 1 is in contact but" in e for e in c.errors)
    # lifting a holding finger mid-rotation leaves one contact (no closure) and lifts while moving
    def lift(d):
        for f in (0, 1, 2):
            if f != 0:
                d["states"][i]["fingers"][f]["contact"] = False
    c = _broken(doc, lift)
    assert any("only 1 finger" in e or "not force closure" in e for e in c.errors)
    assert any("lands or lifts while" in e for e in c.errors)


def test_the_checker_catches_order_range_density_and_rotation(doc):
    # swapping two fingers' parameters changes the cyclic order
    def swap(d):
        s = d["states"][-1]["fingers"]
        s[0], s[1] = s[1], s[0]
    c = _broken(doc, swap)
    assert any("cyclic order" in e for e in c.errors)
    # a tighter range than the gait needs
    c = check(doc, range_limit=math.radians(170))
    assert not c.ok and any("sweeps" in e for e in c.errors)
    # dropping states makes the object jump more than a degree
    c = _broken(doc, lambda d: d.__setitem__("states", d["states"][::3]))
    assert any("turns" in e and "one step" in e for e in c.errors)
    # a wrong claim of the total rotation
    c = _broken(doc, lambda d: d.__setitem__("total_rotation", 2 * math.pi))
    assert any("in all, not the" in e for e in c.errors)
    # a free finger pushed inside the object
    S = doc["states"]
    j = next(i for i, s in enumerate(S) if not s["fingers"][2]["contact"])
    c = _broken(doc, lambda d: d["states"][j]["fingers"][2].__setitem__("point", [0.0, 0.0]))
    assert any(f"state {j}: free finger 2 is inside" in e for e in c.errors)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="smooth closed curve"):
        plan_gait("box:1,1,1")
    with pytest.raises(InvalidInputError, match="mu must be > 0"):
        plan_gait("ellipse:2,1", mu=0.0)
    with pytest.raises(InvalidInputError, match="uses 4 fingers"):
        plan_gait("ellipse:2,1", fingers=3, style="pairs")
    with pytest.raises(InvalidInputError, match="not a gait document"):
        check({"object": "ellipse:2,1"})


@pytest.mark.slow
def test_cli_gait(tmp_path, capsys):
    from polydactyl.cli import main

    assert main(["gait", "ellipse:2,1", "--fingers", "4", "--rotate", "-200", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("object", "fingers", "mu", "range", "total_rotation", "states"):
        assert key in d
    assert d["fingers"] == 4 and d["total_rotation"] == pytest.approx(math.radians(-200))
    f = d["states"][0]["fingers"][0]
    assert set(f) == {"point", "contact", "s"} and check(d).ok
    assert main(["gait", "ellipse:2,1", "--rotate", "100", "--animate", str(tmp_path / "g.gif")]) == 0
    assert (tmp_path / "g.gif").stat().st_size > 10000
    assert main(["gait", "ellipse:2,1", "--range", "120"]) == 2
    assert "it needs at least" in capsys.readouterr().err
    assert np.isfinite(d["needed_range"])
