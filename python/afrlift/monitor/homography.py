"""The camera's view of the window mapped onto the segmenter's image: a homography from the
window's four corners in the camera image.

The segmenter was trained on an orthographic view of the window (:class:`WindowCamera`: the
window fills the image, columns along x, rows down from the top). A real camera sees the window
in perspective; the four corners fix the plane-to-plane map (a homography, exact for the flat
plexiglass and for material close to it). A camera image much larger than the segmenter's is
first shrunk by area averaging, so the resampled frame is not aliased.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


def _check_corners(corners: np.ndarray) -> None:
    """A convex quadrilateral in the order top-left, top-right, bottom-right, bottom-left."""
    # with image rows pointing down, that order turns clockwise on screen: every cross product
    # of consecutive edges is positive
    edges = np.roll(corners, -1, axis=0) - corners
    cross = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    area = 0.5 * float(np.sum(corners[:, 0] * np.roll(corners[:, 1], -1) - np.roll(corners[:, 0], -1) * corners[:, 1]))
    if not (cross > 0).all() or area < 16.0:
        raise ValueError("monitor.window_corners must be a convex quadrilateral of at least 16 px² in "
                         "the order top-left, top-right, bottom-right, bottom-left (clockwise on "
                         f"the image), got {corners.tolist()}")


@dataclass(frozen=True)
class WindowHomography:
    """The map from camera pixels to the segmenter's window image of ``width`` × ``height``.

    ``corners``: (4, 2) camera pixel positions of the window's top-left, top-right,
    bottom-right and bottom-left corners (the outer corners of those pixels' area: the
    window image's (0, 0) and (width, height) edges).
    """

    corners: tuple[tuple[float, float], ...]
    width: int
    height: int

    def __post_init__(self) -> None:
        _check_corners(np.asarray(self.corners, np.float64))

    @property
    def matrix(self) -> np.ndarray:
        """3 × 3 homography, camera (x, y) -> window image (col, row), pixel-edge convention."""
        src = np.asarray(self.corners, np.float32)
        dst = np.array([[0, 0], [self.width, 0], [self.width, self.height], [0, self.height]], np.float32)
        return cv2.getPerspectiveTransform(src, dst)

    def to_window(self, points: np.ndarray) -> np.ndarray:
        """Camera (x, y) points (N, 2) to window image (col, row) positions (pixel edges)."""
        p = np.asarray(points, np.float64).reshape(-1, 1, 2)
        return cv2.perspectiveTransform(p, self.matrix.astype(np.float64)).reshape(-1, 2)

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """Window image (col, row) positions (N, 2) back to camera (x, y) pixels."""
        p = np.asarray(points, np.float64).reshape(-1, 1, 2)
        return cv2.perspectiveTransform(p, np.linalg.inv(self.matrix.astype(np.float64))).reshape(-1, 2)

    def shrink_factor(self) -> int:
        """Integer factor the camera image is shrunk by before warping: about the camera's
        pixels per window pixel (1 when the camera is not finer than the segmenter's image)."""
        c = np.asarray(self.corners, np.float64)
        across = 0.5 * (np.linalg.norm(c[1] - c[0]) + np.linalg.norm(c[2] - c[3])) / self.width
        down = 0.5 * (np.linalg.norm(c[3] - c[0]) + np.linalg.norm(c[2] - c[1])) / self.height
        return max(1, int(np.floor(min(across, down))))

    def rectify(self, frame: np.ndarray) -> np.ndarray:
        """A camera frame (H, W, 3) uint8 -> the window image (height, width, 3) uint8.

        The pixel-edge convention of :attr:`matrix` is turned into OpenCV's pixel-centre one
        (centres at integer positions) on both sides."""
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"frame must be uint8 (H, W, 3), got {frame.dtype} {frame.shape}")
        k = self.shrink_factor()
        img = frame
        if k > 1:
            img = cv2.resize(frame, (max(1, frame.shape[1] // k), max(1, frame.shape[0] // k)),
                             interpolation=cv2.INTER_AREA)
        sx, sy = frame.shape[1] / img.shape[1], frame.shape[0] / img.shape[0]
        # small-image centre (i, j) <- camera position ((i + 0.5) sx, (j + 0.5) sy) edges
        to_cam = np.array([[sx, 0, 0.5 * sx], [0, sy, 0.5 * sy], [0, 0, 1]], np.float64)
        centre_out = np.array([[1, 0, -0.5], [0, 1, -0.5], [0, 0, 1]], np.float64)
        m = centre_out @ self.matrix.astype(np.float64) @ to_cam
        return cv2.warpPerspective(img, m, (self.width, self.height), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_REPLICATE)
