import json
import os

import numpy as np
import pytest

from polydactyl.errors import InvalidInputError
from polydactyl.io import atomic_write_text, dumps, parse_grasp, read_grasp, write_json


def test_read_grasp_fields(tmp_path):
    doc = {"dimension": 3, "mu": [0.1, 0.2], "torque_reference": [0, 0, 0], "torque_scale": 2.0,
           "model": "soft", "torsion": 0.05,
           "contacts": [{"point": [1, 0, 0], "normal": [-1, 0, 0]},
                        {"point": [-1, 0, 0], "normal": [1, 0, 0], "mu": 0.3}]}
    p = tmp_path / "g.json"
    p.write_text(json.dumps(doc))
    g = read_grasp(p)
    np.testing.assert_allclose(g.mu, [0.1, 0.3])
    np.testing.assert_allclose(g.torsion, [0.05, 0.05])
    assert g.torque_scale == 2.0 and g.model == "soft"


def test_parse_errors():
    with pytest.raises(InvalidInputError, match="JSON object"):
        parse_grasp([1, 2])
    with pytest.raises(InvalidInputError, match="'mu' has 1 values for 2"):
        parse_grasp({"mu": [0.1], "contacts": [{"point": [0, 1], "normal": [0, -1]},
                                               {"point": [0, -1], "normal": [0, 1]}]})
    with pytest.raises(InvalidInputError, match="'dimension' must be 2 or 3"):
        parse_grasp({"dimension": 4, "contacts": [{"point": [0, 1], "normal": [0, -1]}]})
    with pytest.raises(InvalidInputError, match="list of numbers"):
        parse_grasp({"contacts": [{"point": ["a", 1], "normal": [0, -1]}]})
    with pytest.raises(InvalidInputError, match="torque_scale"):
        parse_grasp({"torque_scale": -1, "contacts": [{"point": [0, 1], "normal": [0, -1]}]})


def test_directory_is_an_error(tmp_path):
    with pytest.raises(InvalidInputError, match="is a directory"):
        read_grasp(tmp_path)


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    path = tmp_path / "sub" / "x.json"
    write_json(path, {"a": np.float64(1.5), "b": np.arange(3), "c": float("-inf")})
    assert json.loads(path.read_text()) == {"a": 1.5, "b": [0, 1, 2], "c": None}
    atomic_write_text(path, "new")
    assert path.read_text() == "new"
    assert os.listdir(path.parent) == ["x.json"]


def test_dumps_is_strict_json():
    text = dumps({"x": float("nan"), "y": [float("inf"), 1.0]})
    assert "NaN" not in text and "Infinity" not in text


def test_atomic_write_has_ordinary_permissions(tmp_path):
    import os
    import stat

    path = tmp_path / "r.json"
    atomic_write_text(path, "{}")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
