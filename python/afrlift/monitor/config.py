"""MonitorConfig: what the monitor reads, how it maps the camera to the window, what it writes."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from afrlift.elevator.frames import WindowGeometry
from afrlift.reward import RewardConfig

VIDEO_CODECS = ("mp4v", "MJPG")


@dataclass(frozen=True)
class MonitorConfig:
    """One monitoring run (validated on construction: errors name the key, the value and what is
    allowed).

    input: a video file, a folder of images (read in name order) or a stream URL (anything
        ``cv2.VideoCapture`` opens).
    checkpoint: a segmenter checkpoint (``best.pt`` of :func:`afrlift.vision.train.train`). In a
        pipeline run that trains a segmenter (stage ``monitor`` after ``segmenter``), empty
        means that run's own segmenter (``<run>/segmenter/best.pt``).
    window_corners: the plexiglass window's four corners in camera pixels (x, y), in the order
        top-left, top-right, bottom-right, bottom-left (top = the top of the window in the
        scene, left = the up-leg side, as in the segmenter's images).
    geometry: the scene's window (its reward window and red region give Eq. (1)'s boxes).
    width, height: the segmenter's image size in pixels (None: the checkpoint's training size).
    belt_speed: the belt speed [m/s] for Eq. (1)'s speed term. A camera gives no masses, so
        the mass check (the +2 branch) is never taken: R is the penalty or the shaped branch.
    reward: Eq. (1)'s constants.
    max_frames: most frames to process (0: all).
    frame_step: use every n-th frame.
    fps: frame rate of the source (0: as the source reports, else 10); the CSV's time column
        and the overlay video use it.
    batch_size: frames per segmenter call.
    num_threads: the segmenter's torch CPU threads.
    write_masks: write each mask as PNG (masks/00000.png ...).
    codec: the overlay video's codec: "mp4v" (overlay.mp4) or "MJPG" (overlay.avi).
    overlay_max_width: the overlay video is scaled down to at most this width [px].
    samples: frames shown on the report page.
    """

    input: str
    checkpoint: str
    window_corners: tuple[tuple[float, float], ...]
    geometry: WindowGeometry
    width: int | None = None
    height: int | None = None
    belt_speed: float = 1.0
    reward: RewardConfig = field(default_factory=RewardConfig)
    max_frames: int = 0
    frame_step: int = 1
    fps: float = 0.0
    batch_size: int = 8
    num_threads: int = 1
    write_masks: bool = True
    codec: str = "mp4v"
    overlay_max_width: int = 960
    samples: int = 4

    def __post_init__(self) -> None:
        if not isinstance(self.input, str) or not self.input:
            raise ValueError(f"monitor.input must be a path or URL, got {self.input!r}")
        if not isinstance(self.checkpoint, str) or not self.checkpoint:
            raise ValueError(f"monitor.checkpoint must be the path of a checkpoint, got {self.checkpoint!r}")
        try:
            corners = tuple((float(p[0]), float(p[1])) for p in self.window_corners)
            ok = len(corners) == 4 and all(len(p) == 2 for p in self.window_corners)
        except (TypeError, ValueError, IndexError):
            ok = False
        if not ok or not all(math.isfinite(v) for p in corners for v in p):
            raise ValueError("monitor.window_corners must be four [x, y] pixel positions (top-left, "
                             f"top-right, bottom-right, bottom-left), got {self.window_corners!r}")
        object.__setattr__(self, "window_corners", corners)
        if not isinstance(self.geometry, WindowGeometry):
            raise ValueError(f"monitor.geometry must be a WindowGeometry, got {type(self.geometry).__name__}")
        for name in ("width", "height"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, int) or isinstance(v, bool) or not 16 <= v <= 8192):
                raise ValueError(f"monitor.{name} must be None or an integer in [16, 8192] pixels, got {v!r}")
        if (self.width is None) != (self.height is None):
            raise ValueError(f"monitor.width and monitor.height must be given together, got "
                             f"{self.width!r} and {self.height!r}")
        if not (isinstance(self.belt_speed, (int, float)) and self.reward.speed_min <= self.belt_speed
                <= self.reward.speed_max):
            raise ValueError(f"monitor.belt_speed must be a speed in [{self.reward.speed_min}, "
                             f"{self.reward.speed_max}] m/s, got {self.belt_speed!r}")
        for name, lo in (("max_frames", 0), ("frame_step", 1), ("batch_size", 1), ("num_threads", 1),
                         ("overlay_max_width", 64), ("samples", 0)):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < lo:
                raise ValueError(f"monitor.{name} must be an integer >= {lo}, got {v!r}")
        if not isinstance(self.fps, (int, float)) or not math.isfinite(self.fps) or self.fps < 0:
            raise ValueError(f"monitor.fps must be a frame rate >= 0 (0: the source's), got {self.fps!r}")
        if self.codec not in VIDEO_CODECS:
            raise ValueError(f"monitor.codec must be one of {VIDEO_CODECS!r}, got {self.codec!r}")
        if not isinstance(self.write_masks, bool):
            raise ValueError(f"monitor.write_masks must be true or false, got {self.write_masks!r}")
