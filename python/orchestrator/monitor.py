"""``+experiment=monitor``: a camera's video through the segmenter and Eq. (1)
(:func:`afrlift.monitor.run_monitor`), with the scene's window and the reward group's constants.

    python -m orchestrator +experiment=monitor monitor.input=camera.mp4 \\
        monitor.checkpoint=outputs/wood/.../segmenter/best.pt \\
        'monitor.window_corners=[[102,40],[598,52],[590,930],[95,921]]'
"""
from __future__ import annotations

import logging
import pathlib
from dataclasses import dataclass, field
from typing import Any, List, Optional

log = logging.getLogger("orchestrator")


@dataclass
class MonitorSchema:
    """The ``monitor`` section (see :class:`afrlift.monitor.MonitorConfig` for each field)."""

    input: str = ""
    """A video file, a folder of images or a stream URL."""
    checkpoint: str = ""
    """Segmenter checkpoint (best.pt)."""
    window_corners: List[Any] = field(default_factory=list)
    """The window's corners in camera pixels: top-left, top-right, bottom-right, bottom-left."""
    width: Optional[int] = None
    """Segmenter image width [px] (None: the checkpoint's training size)."""
    height: Optional[int] = None
    """Segmenter image height [px] (None: the checkpoint's training size)."""
    belt_speed: float = 1.0
    """Belt speed [m/s] for Eq. (1)'s speed term."""
    max_frames: int = 0
    """Most frames to process (0: all)."""
    frame_step: int = 1
    """Use every n-th frame."""
    fps: float = 0.0
    """Frame rate (0: the source's, else 10)."""
    batch_size: int = 8
    """Frames per segmenter call."""
    num_threads: int = 1
    """Torch CPU threads."""
    write_masks: bool = True
    """Write each mask as PNG."""
    codec: str = "mp4v"
    """Overlay video codec: mp4v (overlay.mp4) or MJPG (overlay.avi)."""
    overlay_max_width: int = 960
    """Overlay video width cap [px]."""
    samples: int = 4
    """Frames shown on the report page."""


def _path(p: str, base: pathlib.Path) -> str:
    if "://" in p or not p:
        return p
    q = pathlib.Path(p).expanduser()
    return str(q if q.is_absolute() else base / q)


def stage_monitor(plan, section: dict, out: pathlib.Path, base: pathlib.Path) -> dict:
    """Build the MonitorConfig from the ``monitor`` section and the plan (scene window, reward
    constants), run it into ``out/monitor`` and return its result as a dict."""
    from afrlift.elevator.geometry import window_geometry
    from afrlift.monitor import MonitorConfig, run_monitor
    cfg = MonitorConfig(input=_path(section["input"], base), checkpoint=_path(section["checkpoint"], base),
                        window_corners=tuple(tuple(c) for c in section["window_corners"]),
                        geometry=window_geometry(plan.scene), reward=plan.reward,
                        **{k: section[k] for k in ("width", "height", "belt_speed", "max_frames", "frame_step",
                                                    "fps", "batch_size", "num_threads", "write_masks", "codec",
                                                    "overlay_max_width", "samples")})
    res = run_monitor(cfg, out / "monitor")
    log.info("monitor: %d frames, mean R %.3f, branches %s, segmenter %.1f CPU ms/frame, report %s",
             res.n_frames, res.mean_reward, res.branches, res.segmenter_ms_per_frame, res.report)
    return res.to_dict()
