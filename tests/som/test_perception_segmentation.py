import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial.distance import pdist, squareform
from sklearn.cluster import KMeans
from sklearn.metrics import adjusted_rand_score

from agents.som.perception.segmentation import (
    euclidean_clusters,
    fit_ground_plane,
    kmeans,
    voxel_downsample,
)
from tests.som.perception_scene import small_scene


def test_ground_removal_and_clustering_recover_the_scene_objects():
    small = small_scene()
    seg, cloud = small.perception.segmentation, small.cloud
    n_true = len(small.scene.objects)
    assert seg.n_objects == n_true
    # Each true object maps to one cluster holding >= 95 % of its points, and each cluster's
    # points come (>= 95 %) from one object.
    matched = set()
    for obj in range(n_true):
        mine = seg.raw_object[cloud.labels == obj]
        found, counts = np.unique(mine[mine >= 0], return_counts=True)
        best = found[np.argmax(counts)]
        assert counts.max() / len(mine) >= 0.95, (obj, counts.max() / len(mine))
        matched.add(int(best))
        purity = np.mean(cloud.labels[seg.raw_object == best] == obj)
        assert purity >= 0.95
    assert matched == set(range(n_true))
    # Ground points are removed: almost every point labelled ground by the ray caster is.
    assert np.mean(seg.is_ground[cloud.labels == -1]) > 0.99
    assert seg.n_parts == 5 * n_true


def test_ransac_recovers_a_tilted_plane_among_outliers():
    rng = np.random.default_rng(0)
    normal = np.array([0.1, -0.2, 1.0]) / np.linalg.norm([0.1, -0.2, 1.0])
    xy = rng.uniform(-10, 10, size=(3000, 2))
    z = -(normal[0] * xy[:, 0] + normal[1] * xy[:, 1] + 0.5) / normal[2]
    plane_pts = np.column_stack([xy, z + rng.normal(0, 0.01, 3000)])
    outliers = rng.uniform(-10, 10, size=(1000, 3)) + [0, 0, 5]
    plane = fit_ground_plane(np.vstack([plane_pts, outliers]), 0.05, 100, 2000, seed=1)
    np.testing.assert_allclose(plane[:3], normal, atol=2e-3)
    assert abs(plane[3] - 0.5) < 0.01


def test_euclidean_clusters_match_connected_components_of_the_distance_graph():
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 5, size=(400, 3))
    labels = euclidean_clusters(pts, 0.45)
    adjacency = squareform(pdist(pts)) < 0.45
    n, ref = connected_components(coo_matrix(adjacency), directed=False)
    assert labels.max() + 1 == n
    assert adjusted_rand_score(labels, ref) == 1.0
    assert labels[0] == 0 and np.all(np.diff(np.maximum.accumulate(labels)) <= 1)


def test_voxel_downsample_centroids_and_counts():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, size=(500, 3))
    centroids, counts, inverse = voxel_downsample(pts, 0.25)
    keys = np.floor(pts / 0.25).astype(int)
    assert len(centroids) == len({tuple(k) for k in keys}) and counts.sum() == 500
    for v in range(len(centroids)):
        np.testing.assert_allclose(centroids[v], pts[inverse == v].mean(axis=0))
        assert len({tuple(k) for k in keys[inverse == v]}) == 1


@pytest.mark.parametrize("seed", range(5))
def test_kmeans_finds_separated_blobs_like_sklearn(seed):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-10, 10, size=(5, 3))
    pts = np.vstack([rng.normal(c, 0.3, size=(80, 3)) for c in centres])
    ours = kmeans(pts, 5, seed=seed)
    ref = KMeans(5, n_init=10, random_state=seed).fit(pts).labels_
    assert adjusted_rand_score(ours, ref) == 1.0
    np.testing.assert_array_equal(kmeans(pts, 5, seed=seed), ours)  # seeded
    assert kmeans(pts[:4], 5, seed=0).tolist() == [0, 1, 2, 3]
