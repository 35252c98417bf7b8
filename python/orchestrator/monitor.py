"""The ``monitor`` section into the monitor stage's config (:class:`MonitorStageConfig`), with the
scene's window and the reward group's constants.

Alone (``+experiment=monitor``, ``stages: [monitor]``), with a checkpoint of an earlier run::

    python -m orchestrator +experiment=monitor monitor.input=camera.mp4 \\
        monitor.checkpoint=outputs/wood/.../segmenter/best.pt \\
        'monitor.window_corners=[[102,40],[598,52],[590,930],[95,921]]'

or in the main job, after its segmenter (whose checkpoint it uses unless ``monitor.checkpoint``
is given), where its Fig. 19 panel joins the run's report::

    python -m orchestrator +experiment=wood monitor.input=camera.mp4 \\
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


def monitor_stage_config(section: dict, scene, reward, stages: tuple[str, ...], base: pathlib.Path,
                         run_dir: pathlib.Path):
    """The monitor stage's config, or None where no camera input is given and the monitor does
    not run alone (the stage is then skipped). Raises ValueError naming the key (through
    :class:`MonitorConfig`'s checks) for a bad input, checkpoint or corners."""
    from afrlift.elevator.geometry import window_geometry
    from afrlift.monitor import MonitorConfig
    from afrlift.pipeline.configs import MonitorStageConfig
    from afrlift.pipeline.publish import MONITOR_DIR, SEGMENTER_CHECKPOINT
    from afrlift.pipeline.stages import MONITOR
    alone = tuple(stages) == (MONITOR,)
    if not section["input"] and not alone:
        return None
    own = not section["checkpoint"]
    rest = {k: v for k, v in section.items() if k not in ("input", "checkpoint", "window_corners")}
    cfg = MonitorConfig(input=_path(section["input"], base),
                        checkpoint=str(run_dir / SEGMENTER_CHECKPOINT) if own else _path(section["checkpoint"], base),
                        window_corners=section["window_corners"],   # MonitorConfig checks and converts
                        geometry=window_geometry(scene), reward=reward, **rest)
    if own and alone:
        raise ValueError("monitor.checkpoint must be the path of a checkpoint when the monitor runs "
                         "alone (stages [monitor] train no segmenter), got ''; or add "
                         "monitor.input to a run that trains one (+experiment=wood monitor.input=...)")
    if MONITOR not in stages:
        log.warning("config 'monitor.input' = %r is set but 'stages' %s has no 'monitor': the camera "
                    "is not read in this run", cfg.input, list(stages))
    return MonitorStageConfig(monitor=cfg, out_dir=run_dir / MONITOR_DIR, own_segmenter=own)
