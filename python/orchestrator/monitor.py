"""``+experiment=monitor``: a camera's video through the segmenter and Eq. (1)
(:func:`afrlift.monitor.run_monitor`), with the scene's window and the reward group's constants.

    python -m orchestrator +experiment=monitor monitor.input=camera.mp4 \\
        monitor.checkpoint=outputs/wood/.../segmenter/best.pt \\
        'monitor.window_corners=[[102,40],[598,52],[590,930],[95,921]]'
"""
from __future__ import annotations

import logging
import pathlib

log = logging.getLogger("orchestrator")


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
    rest = {k: v for k, v in section.items() if k not in ("input", "checkpoint", "window_corners")}
    cfg = MonitorConfig(input=_path(section["input"], base), checkpoint=_path(section["checkpoint"], base),
                        window_corners=tuple(tuple(c) for c in section["window_corners"]),
                        geometry=window_geometry(plan.scene), reward=plan.reward, **rest)
    res = run_monitor(cfg, out / "monitor")
    log.info("monitor: %d frames, mean R %.3f, branches %s, segmenter %.1f CPU ms/frame, report %s",
             res.n_frames, res.mean_reward, res.branches, res.segmenter_ms_per_frame, res.report)
    return res.to_dict()
