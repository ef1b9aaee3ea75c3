import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# the default profile draws the same examples on every run (derandomize: a test's examples follow from its
# name), so CI passes or fails the same way each time; HYPOTHESIS_PROFILE=thorough explores ten times as
# many, randomly
settings.register_profile(
    "ci", max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "thorough", max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# convex decompositions are kept on disk between runs (polydactyl.physics._model.cache_dir): the tests use a
# fresh folder, not the user's cache
os.environ.setdefault("POLYDACTYL_CACHE_DIR", tempfile.mkdtemp(prefix="polydactyl-test-cache-"))


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_rotation(rng, d):
    q, r = np.linalg.qr(rng.normal(size=(d, d)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def random_grasps(rng, b, k, d, spread=0.5):
    """Contacts on a rough sphere with normals perturbed from the inward radial direction."""
    p = rng.normal(size=(b, k, d))
    n = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    n = n + spread * rng.normal(size=n.shape)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return p, n
