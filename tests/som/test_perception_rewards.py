import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import logsumexp
from sklearn.covariance import LedoitWolf

from agents.som.perception import MahalanobisMetric, PerceptionConfig, esf_descriptor, part_rewards
from agents.som.perception.descriptor import canonical_frame
from agents.som.perception.recogniser import Recogniser, RecognitionDatabase, path_samples
from tests.som.perception_scene import small_scene


def _yaw(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("theta", [0.4, 1.9, -2.7, math.pi])
def test_descriptor_is_invariant_to_translation_and_yaw(theta):
    per = small_scene().perception
    for part in per.parts[::7]:
        d = esf_descriptor(part.points, seed=3)
        moved = part.points @ _yaw(theta).T + np.array([12.0, -7.5, 0.3])
        d2 = esf_descriptor(moved, seed=3)
        # Identical triples and canonical frame; float round-off may move a point across a
        # grid cell boundary, which changes a few line classes at most.
        assert np.abs(d - d2).sum() < 0.02, np.abs(d - d2).sum()


def test_descriptor_histograms_are_normalised_and_tell_shapes_apart():
    rng = np.random.default_rng(0)
    box = rng.uniform([-1, -0.5, 0], [1, 0.5, 0.8], size=(800, 3))
    pole = np.column_stack([rng.normal(0, 0.03, (800, 2)), rng.uniform(0, 3, 800)])
    db, dp = esf_descriptor(box), esf_descriptor(pole)
    assert db.shape == (10 * 32,)
    for d in (db, dp):
        sums = [d[:96].sum(), d[96:128].sum(), d[128:224].sum(), d[224:].sum()]
        np.testing.assert_allclose(sums, 1.0)
    assert np.abs(db - dp).sum() > 0.5
    frame = canonical_frame(box @ _yaw(0.8).T)
    np.testing.assert_allclose(frame.mean(axis=0), 0.0, atol=1e-12)
    cov = np.cov(frame[:, :2].T)
    assert abs(cov[0, 1]) < 1e-9 and cov[0, 0] >= cov[1, 1]


def test_metric_matches_ledoit_wolf_precision():
    rng = np.random.default_rng(1)
    x, y = rng.random((30, 50)), rng.random((4, 50))
    precision = LedoitWolf().fit(x).precision_
    diff = y[:, None] - x[None]
    ref = np.sqrt(np.einsum("ijk,kl,ijl->ij", diff, precision, diff))
    np.testing.assert_allclose(MahalanobisMetric(x).pairwise(y, x), ref, rtol=1e-8)


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 8), st.integers(1, 6), st.integers(0, 10_000))
def test_rewards_sum_to_ten_per_object_before_rounding(n_objects, parts_each, seed):
    rng = np.random.default_rng(seed)
    objects = np.repeat(np.arange(n_objects), parts_each)
    desc = rng.random((len(objects), 12))
    raw, rounded = part_rewards(desc, objects)
    sums = np.bincount(objects, weights=raw)
    np.testing.assert_allclose(sums, 10.0)
    assert np.all(rounded == np.maximum(1, np.rint(raw))) and rounded.min() >= 1
    # temperature 1 is the literal formula: exp(sum of distances), normalised per object.
    lit, _ = part_rewards(desc, objects, temperature=1.0)
    summed = MahalanobisMetric(desc).pairwise(desc).sum(axis=1)
    for o in range(n_objects):
        s = summed[objects == o]
        np.testing.assert_allclose(lit[objects == o], 10 * np.exp(s - logsumexp(s)))


def test_scene_rewards_are_mostly_low_integers_and_sum_to_ten_per_object():
    per = small_scene().perception
    raw = np.array([p.raw_reward for p in per.parts])
    obj = np.array([p.object for p in per.parts])
    np.testing.assert_allclose(np.bincount(obj, weights=raw), 10.0)
    rewards = np.array([p.reward for p in per.parts])
    assert set(np.unique(rewards)) <= set(range(1, 11))
    assert np.mean(rewards <= 2) >= 0.5  # [S]: 1 or 2 most likely
    nodes = per.nodes()
    assert len(nodes) == len(per.parts) and nodes[0].reward == rewards[0]


def test_perception_config_errors_name_the_field():
    with pytest.raises(ValueError, match="PerceptionConfig.n_parts"):
        PerceptionConfig(n_parts=0)
    with pytest.raises(ValueError, match="PerceptionConfig.range_min"):
        PerceptionConfig(range_min=5.0)


def _database(n_objects=4, n_views=3, dim=6, seed=0, spread=0.05):
    rng = np.random.default_rng(seed)
    means = rng.normal(size=(n_objects, 1, dim))
    train = means + spread * rng.normal(size=(n_objects, n_views, dim))
    test = means + spread * rng.normal(size=(n_objects, n_views, dim))
    centres = np.array([[5.0 * j, 0.0] for j in range(n_objects)])
    bearings = 2 * np.pi * np.arange(n_views) / n_views
    return RecognitionDatabase(centres, np.full(n_objects, 0.5), bearings, train, test)


def test_recogniser_posterior_and_entropy():
    rec = Recogniser(_database())
    ll = rec.log_likelihood(rec.db.test[:, 0])
    np.testing.assert_allclose(np.exp(ll).sum(axis=1), 1.0)
    assert np.all(ll.argmax(axis=1) == np.arange(4))  # well-separated objects are recognised
    prior = rec.entropy([set()] * 4)
    assert prior == pytest.approx(4 * math.log(4))
    one = rec.entropy([{0}, set(), set(), set()])
    three = rec.entropy([{0, 1, 2}, set(), set(), set()])
    assert three <= one < prior


def test_observed_views_follow_the_path_bearings():
    rec = Recogniser(_database(n_objects=1, n_views=4))
    # A path passing east of object 0 at 2 m from its footprint sees only viewpoint 0 (bearing 0).
    path = np.array([[2.5, -0.5], [2.5, 0.5]])
    views = rec.observed_views(path_samples(path, closed=False, step=0.1))
    assert views == [{0}]
    far = rec.observed_views(np.array([[20.0, 0.0]]))
    assert far == [set()]
    pts = path_samples(np.array([[0, 0], [1, 0], [1, 1]]), closed=True, step=0.5)
    assert len(pts) == 1 + 2 + 2 + 3 and np.allclose(pts[-1], [0, 0])
