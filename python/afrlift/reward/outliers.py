"""Outlier removal with DBSCAN semantics (article Section 2.2.4; Ester et al. 1996).

Two exact implementations of the same definition, both held against
``sklearn.cluster.DBSCAN`` in the tests:

* :class:`DBSCAN` / :func:`dbscan` for a point set X of shape (n, d): neighbour counts and the
  core graph from a k-d tree, clusters as connected components of the core graph. Labels match
  scikit-learn exactly, including its numbering (clusters in order of their lowest core index)
  and its rule for border points (the lowest-numbered cluster that has a core point within eps).
* :func:`mask_noise` / :func:`remove_outliers` for a boolean image: the white pixels are the
  points, and the count of white pixels within eps of each pixel is a convolution of the mask
  with a disc of radius eps. Core pixels are white pixels whose count reaches min_samples; a
  white pixel is noise when no core pixel lies within eps (a second convolution). Cost is
  O(H W log(H W)) whatever the number of white pixels.

"Within eps" is ``distance <= eps`` and a point counts itself, as in scikit-learn.
"""
from __future__ import annotations

import math

import numpy as np

from afrlift.validation import is_int, is_real, require

# scipy is imported where it is used: importing the reward (and the config schema that reads
# RewardConfig) stays cheap; scipy.signal alone costs most of a second.


def _require_parameters(eps: float, min_samples: int) -> None:
    """DBSCAN's two parameters; numpy scalars count as the numbers they hold."""
    e = eps.item() if isinstance(eps, (np.floating, np.integer)) else eps
    require(is_real(e, 0.0, math.inf, lo_open=True), "DBSCAN", "eps", eps, "a finite number > 0")
    m = min_samples.item() if isinstance(min_samples, np.integer) else min_samples
    require(is_int(m, 1, math.inf), "DBSCAN", "min_samples", min_samples, "an integer >= 1")


class DBSCAN:
    """Density-based clustering, exact, with scikit-learn's interface and labels.

    Parameters
    ----------
    eps : float, default 0.5
        Neighbourhood radius (Euclidean, inclusive).
    min_samples : int, default 5
        Points within eps (the point included) that make a core point.

    Attributes (after :meth:`fit`)
    ------------------------------
    labels_ : ndarray of int, shape (n,)
        Cluster index per point, -1 for noise.
    core_sample_indices_ : ndarray of int, shape (n_core,)
        Indices of the core points, ascending.
    components_ : ndarray, shape (n_core, d)
        The core points.

    Example
    -------
    >>> DBSCAN(eps=1.5, min_samples=2).fit([[0, 0], [1, 0], [9, 9]]).labels_
    array([ 0,  0, -1])
    """

    def __init__(self, eps: float = 0.5, min_samples: int = 5) -> None:
        self.eps = eps
        self.min_samples = min_samples

    def fit(self, X, y=None) -> "DBSCAN":
        """Cluster X of shape (n, d); returns self."""
        _require_parameters(self.eps, self.min_samples)
        X = np.asarray(X, dtype=float)
        if X.ndim != 2:
            raise ValueError(f"X must have shape (n_samples, n_features), got {X.shape}")
        if not np.all(np.isfinite(X)):
            raise ValueError("X must contain only finite values")
        n = X.shape[0]
        eps = float(self.eps)
        labels = np.full(n, -1, dtype=np.intp)
        core_idx = np.zeros(0, dtype=np.intp)
        if n:
            from scipy.spatial import cKDTree
            tree = cKDTree(X)
            counts = tree.query_ball_point(X, r=eps, return_length=True)
            core = np.asarray(counts) >= self.min_samples
            core_idx = np.flatnonzero(core)
            if core_idx.size:
                labels_core = self._core_labels(X[core_idx], eps)
                labels[core_idx] = labels_core
                other = np.flatnonzero(~core)
                if other.size:
                    labels[other] = self._border_labels(X[other], X[core_idx], labels_core, eps)
        self.labels_ = labels
        self.core_sample_indices_ = core_idx
        self.components_ = X[core_idx].copy()
        return self

    def fit_predict(self, X, y=None) -> np.ndarray:
        """:meth:`fit` and return ``labels_``."""
        return self.fit(X).labels_

    @staticmethod
    def _core_labels(core_pts: np.ndarray, eps: float) -> np.ndarray:
        """Connected components of the eps-graph of the core points, numbered in order of
        their lowest member (scikit-learn's discovery order)."""
        from scipy import sparse
        from scipy.sparse.csgraph import connected_components
        from scipy.spatial import cKDTree
        m = core_pts.shape[0]
        pairs = cKDTree(core_pts).query_pairs(eps, output_type="ndarray")
        graph = sparse.coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])),
                                  shape=(m, m)) if len(pairs) else sparse.coo_matrix((m, m))
        n_comp, comp = connected_components(graph, directed=False)
        _, first = np.unique(comp, return_index=True)
        order = np.empty(n_comp, dtype=np.intp)
        order[np.argsort(first)] = np.arange(n_comp)
        return order[comp]

    @staticmethod
    def _border_labels(pts: np.ndarray, core_pts: np.ndarray, core_labels: np.ndarray,
                       eps: float) -> np.ndarray:
        """Lowest cluster label among the core points within eps of each point; -1 if none."""
        from scipy.spatial import cKDTree
        sdm = cKDTree(pts).sparse_distance_matrix(cKDTree(core_pts), eps, output_type="ndarray")
        big = np.iinfo(np.intp).max
        out = np.full(pts.shape[0], big, dtype=np.intp)
        if len(sdm):
            np.minimum.at(out, sdm["i"], core_labels[sdm["j"]])
        out[out == big] = -1
        return out


def dbscan(X, eps: float = 0.5, min_samples: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Function form of :class:`DBSCAN`: returns (core_sample_indices, labels)."""
    est = DBSCAN(eps=eps, min_samples=min_samples).fit(X)
    return est.core_sample_indices_, est.labels_


def disc_kernel(eps: float) -> np.ndarray:
    """Pixel offsets (dr, dc) with dr² + dc² <= eps², as a float image of shape (2k+1, 2k+1)."""
    k = int(math.floor(eps))
    d = np.arange(-k, k + 1)
    return ((d[:, None] ** 2 + d[None, :] ** 2) <= eps * eps).astype(float)


def _as_mask(mask) -> np.ndarray:
    m = np.asarray(mask)
    if m.ndim != 2:
        raise ValueError(f"mask must have shape (H, W), got {m.shape}")
    if m.dtype != bool:
        if not np.all((m == 0) | (m == 1)):
            raise ValueError("mask must be boolean or contain only 0 and 1")
        m = m.astype(bool)
    return m


def _count_within(image: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Exact integer counts of True pixels of ``image`` within the kernel around each pixel."""
    from scipy.signal import fftconvolve
    return np.rint(fftconvolve(image.astype(float), kernel, mode="same")).astype(np.int64)


def mask_noise(mask, eps: float, min_samples: int) -> np.ndarray:
    """DBSCAN noise of the white pixels of a mask.

    Parameters
    ----------
    mask : array of bool or {0, 1}, shape (H, W)
    eps : float
        Radius in pixels (inclusive).
    min_samples : int
        White pixels within eps (the pixel itself included) that make a core pixel.

    Returns
    -------
    ndarray of bool, shape (H, W): True at white pixels that DBSCAN labels -1.
    """
    _require_parameters(eps, min_samples)
    m = _as_mask(mask)
    if not m.any():
        return np.zeros_like(m)
    kernel = disc_kernel(float(eps))
    core = m & (_count_within(m, kernel) >= min_samples)
    if not core.any():
        return m.copy()
    reached = _count_within(core, kernel) > 0
    return m & ~reached


def remove_outliers(mask, eps: float, min_samples: int) -> np.ndarray:
    """The mask without its DBSCAN noise pixels (bool, shape (H, W))."""
    m = _as_mask(mask)
    return m & ~mask_noise(m, eps, min_samples)
