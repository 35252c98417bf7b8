"""The fast DBSCAN (point sets and masks) gives exactly scikit-learn's labels."""
import numpy as np
import pytest
from sklearn.cluster import DBSCAN as SkDBSCAN

from afrlift.reward.outliers import DBSCAN, dbscan, disc_kernel, mask_noise, remove_outliers


def sk_labels(X, eps, min_samples):
    return SkDBSCAN(eps=eps, min_samples=min_samples, algorithm="kd_tree").fit(X).labels_


def parabola_mask(w, h, rng, noise=0.003):
    rows, cols = np.mgrid[0:h, 0:w]
    centre = h * (0.15 + 1.6 * (cols / w - 0.2) ** 2)
    band = (np.abs(rows - centre) < 0.06 * h) & (rng.random((h, w)) < 0.7)
    return band | (rng.random((h, w)) < noise)


def test_fast_dbscan_labels_match_sklearn_on_random_point_sets():
    rng = np.random.default_rng(0)
    for trial in range(60):
        n = int(rng.integers(1, 500))
        d = int(rng.integers(1, 4))
        if trial % 3 == 0:  # blobs plus background, with duplicates
            centres = rng.uniform(0, 10, (4, d))
            X = centres[rng.integers(4, size=n)] + rng.normal(0, 0.4, (n, d))
            X[: n // 10] = X[0]
        else:
            X = rng.uniform(0, 10, (n, d))
        eps = float(rng.uniform(0.1, 2.0))
        ms = int(rng.integers(1, 10))
        np.testing.assert_array_equal(DBSCAN(eps=eps, min_samples=ms).fit(X).labels_,
                                      sk_labels(X, eps, ms), err_msg=f"trial {trial}")


@pytest.mark.parametrize("w,h,eps,ms", [(160, 96, 9.33, 5), (248, 160, 15.0, 5),
                                        (248, 160, 15.0, 40), (160, 96, 3.0, 3)])
def test_fast_dbscan_noise_matches_sklearn_on_mask_like_frames(w, h, eps, ms):
    m = parabola_mask(w, h, np.random.default_rng(w + ms))
    pts = np.argwhere(m)
    sk = sk_labels(pts, eps, ms)
    noise = mask_noise(m, eps, ms)
    np.testing.assert_array_equal(noise[pts[:, 0], pts[:, 1]], sk == -1)
    assert not noise[~m].any()
    np.testing.assert_array_equal(DBSCAN(eps, ms).fit(pts).labels_, sk)
    kept = remove_outliers(m, eps, ms)
    np.testing.assert_array_equal(kept, m & ~noise)


def test_mask_noise_matches_sklearn_at_article_resolution_eps_30():
    rng = np.random.default_rng(3)
    m = np.zeros((320, 496), dtype=bool)
    m[100:140, 150:260] = rng.random((40, 110)) < 0.3
    m |= rng.random((320, 496)) < 0.004
    pts = np.argwhere(m)
    sk = sk_labels(pts, 30.0, 5)
    np.testing.assert_array_equal(mask_noise(m, 30.0, 5)[pts[:, 0], pts[:, 1]], sk == -1)


def test_neighbourhood_is_inclusive_like_sklearn():
    X = np.array([[0, 0], [3, 4], [100, 100]], dtype=float)  # first two exactly 5 apart
    np.testing.assert_array_equal(DBSCAN(eps=5.0, min_samples=2).fit(X).labels_, [0, 0, -1])
    np.testing.assert_array_equal(sk_labels(X, 5.0, 2), [0, 0, -1])
    assert disc_kernel(5.0)[5 + 3, 5 + 4] == 1.0 and disc_kernel(4.99)[4 + 3, 4 + 4] == 0.0


def test_function_wrapper_returns_core_indices_and_labels():
    X = [[0, 0], [0, 1], [1, 0], [10, 10]]
    core, labels = dbscan(X, eps=1.5, min_samples=3)
    np.testing.assert_array_equal(core, [0, 1, 2])
    np.testing.assert_array_equal(labels, [0, 0, 0, -1])


def test_bad_parameters_raise_value_error_naming_them():
    with pytest.raises(ValueError, match="eps' = -1"):
        DBSCAN(eps=-1).fit([[0.0, 0.0]])
    with pytest.raises(ValueError, match="min_samples' = 0"):
        mask_noise(np.zeros((4, 4), bool), 2.0, 0)
    with pytest.raises(ValueError, match=r"shape \(H, W\)"):
        mask_noise(np.zeros((4, 4, 3), bool), 2.0, 3)
