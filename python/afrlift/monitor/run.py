"""run_monitor: a camera's frames through the homography, the segmenter and Eq. (1)."""
from __future__ import annotations

import json
import pathlib
import time
from collections import Counter
from dataclasses import asdict, dataclass

import numpy as np

from afrlift._atomic import write_text_atomic
from afrlift.monitor.config import MonitorConfig
from afrlift.monitor.frame_terms import frame_terms
from afrlift.monitor.homography import WindowHomography
from afrlift.monitor.outputs import (OverlayVideo, draw_overlay, figure19, plot_terms, write_report,
                                     write_terms_csv)
from afrlift.monitor.source import frame_source, probe
from afrlift.reward import regions_for_mask
from afrlift.vision._files import write_png


@dataclass(frozen=True)
class MonitorResult:
    """What a monitoring run wrote and measured (paths relative to nothing: absolute or as given).

    ``n_frames``: frames processed; ``image_size``: (height, width) of the segmenter's images;
    ``fps``: frame rate used for times and the video; ``mean_reward``, ``branches`` (frames
    per Eq. (1) branch), ``mean_share``, ``mean_red_fraction``; ``segmenter_ms_per_frame``:
    CPU time of the segmenter per frame (this process); the files: ``masks_dir`` (None if not
    written), ``overlay_video``, ``terms_csv``, ``plot``, ``report``, ``summary``, ``samples``."""

    n_frames: int
    image_size: tuple[int, int]
    fps: float
    mean_reward: float
    branches: dict
    mean_share: float
    mean_red_fraction: float
    segmenter_ms_per_frame: float
    masks_dir: pathlib.Path | None
    overlay_video: pathlib.Path
    terms_csv: pathlib.Path
    plot: pathlib.Path
    report: pathlib.Path
    summary: pathlib.Path
    samples: tuple[pathlib.Path, ...]
    figure: pathlib.Path | None = None

    def to_dict(self) -> dict:
        return {k: (str(v) if isinstance(v, pathlib.Path) else [str(s) for s in v] if k == "samples" else v)
                for k, v in asdict(self).items()}


def _image_size(config: MonitorConfig) -> tuple[int, int]:
    if config.width is not None:
        return config.height, config.width
    from afrlift.vision.checkpoint import load_checkpoint
    size = load_checkpoint(config.checkpoint).get("image_size")
    if not size:
        raise ValueError(f"monitor.checkpoint {config.checkpoint!r} records no training image size; "
                         "set monitor.width and monitor.height")
    return int(size[0]), int(size[1])


def run_monitor(config: MonitorConfig, out_dir, *, segmenter=None) -> MonitorResult:
    """Process ``config.input`` and write into ``out_dir``: ``masks/`` (PNG per frame), the
    overlay video, ``terms.csv`` (the reward's terms per frame), ``reward.png``, ``samples/``,
    ``report.html`` and ``summary.json``.

    ``segmenter``: anything with ``predict(frames (N, H, W, 3) uint8) -> bool (N, H, W)``
    (default: :class:`afrlift.vision.Segmenter` from ``config.checkpoint``)."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    info = probe(config.input)                        # fails early on a missing input
    height, width = _image_size(config)
    if segmenter is None:
        from afrlift.vision import Segmenter
        segmenter = Segmenter.from_checkpoint(config.checkpoint, num_threads=config.num_threads,
                                              batch_size=config.batch_size)
    hom = WindowHomography(config.window_corners, width, height)
    regions = regions_for_mask(config.geometry, (height, width))
    fps = config.fps or info.fps or 10.0
    masks_dir = out / "masks" if config.write_masks else None
    video = OverlayVideo(out / ("overlay.mp4" if config.codec == "mp4v" else "overlay.avi"),
                         config.codec, fps, config.overlay_max_width)
    expected = info.n_frames // config.frame_step if info.n_frames else 0
    if config.max_frames:
        expected = min(expected, config.max_frames) if expected else config.max_frames
    sample_at = set(np.unique(np.linspace(0, max(0, expected - 1), config.samples).round().astype(int)).tolist()) \
        if expected and config.samples else set(range(config.samples))
    rows: list[dict] = []
    samples: list[pathlib.Path] = []
    panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]] = []
    seg_cpu = 0.0
    batch: list[tuple[int, np.ndarray, np.ndarray]] = []

    def flush() -> None:
        nonlocal seg_cpu
        windows = np.stack([b[2] for b in batch])
        c0 = time.process_time()
        masks = np.asarray(segmenter.predict(windows), bool)
        seg_cpu += time.process_time() - c0
        for (src_idx, cam, window), mask, terms in zip(batch, masks, frame_terms(masks, regions, config.belt_speed,
                                                                             config.reward)):
            k = len(rows)
            rows.append({"frame": k, "source_index": src_idx, "time_s": src_idx / fps,
                         "window_px": terms.window_px, "red_px": terms.red_px, "outlier_px": terms.outlier_px,
                         "share": terms.share, "red_fraction": terms.red_fraction, "empty": terms.empty,
                         "branch": terms.branch, "reward": terms.reward})
            if masks_dir is not None:
                write_png(masks_dir / f"{k:05d}.png", mask)
            overlay = draw_overlay(cam, mask, hom, regions, terms, f"frame {k}")
            video.write(overlay)
            if k in sample_at:
                p = out / "samples" / f"frame_{k:05d}.png"
                write_png(p, overlay)
                samples.append(p)
                panels.append((f"frame {k}", overlay, window, mask))
        batch.clear()

    try:
        for src_idx, frame in frame_source(config.input, step=config.frame_step, max_frames=config.max_frames):
            batch.append((src_idx, frame, hom.rectify(frame)))
            if len(batch) >= config.batch_size:
                flush()
        if batch:
            flush()
    except BaseException:
        video.close(keep=False)
        raise
    if not rows:
        video.close(keep=False)
        raise ValueError(f"monitor.input {config.input!r} gave no frames")
    video.close()
    write_terms_csv(out / "terms.csv", rows)
    plot_terms(out / "reward.png", rows, config.reward.red_threshold)
    if panels:
        figure19(out / "fig19_monitor.png", panels)
    rewards = np.array([r["reward"] for r in rows])
    result = MonitorResult(
        n_frames=len(rows), image_size=(height, width), fps=float(fps), mean_reward=float(rewards.mean()),
        branches=dict(Counter(r["branch"] for r in rows)),
        mean_share=float(np.mean([r["share"] for r in rows])),
        mean_red_fraction=float(np.mean([r["red_fraction"] for r in rows])),
        segmenter_ms_per_frame=1e3 * seg_cpu / len(rows), masks_dir=masks_dir, overlay_video=video.path,
        terms_csv=out / "terms.csv", plot=out / "reward.png", report=out / "report.html",
        summary=out / "summary.json", samples=tuple(samples),
        figure=out / "fig19_monitor.png" if panels else None)
    summary = {"input": config.input, "checkpoint": config.checkpoint, "frames": len(rows),
               "image_size (h, w)": list(result.image_size), "fps": result.fps,
               "window_corners": [list(c) for c in config.window_corners], "belt_speed": config.belt_speed,
               "mean R": round(result.mean_reward, 4), "branches": result.branches,
               "mean share": round(result.mean_share, 4), "mean red-region share": round(result.mean_red_fraction, 4),
               "segmenter CPU ms per frame": round(result.segmenter_ms_per_frame, 2)}
    write_report(out / "report.html", summary, [str(p.relative_to(out)) for p in samples]
                 + (["fig19_monitor.png"] if panels else []), "reward.png")
    write_text_atomic(out / "summary.json", json.dumps(result.to_dict(), indent=1))
    return result
