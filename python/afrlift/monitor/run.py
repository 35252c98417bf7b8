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


def _sample_indices(config: MonitorConfig, n_source_frames: int) -> set[int]:
    """Frames shown on the report page: ``config.samples`` spread evenly over the frames the
    run expects (the first ones where the source does not tell its length)."""
    expected = n_source_frames // config.frame_step if n_source_frames else 0
    if config.max_frames:
        expected = min(expected, config.max_frames) if expected else config.max_frames
    if not (expected and config.samples):
        return set(range(config.samples))
    return set(np.unique(np.linspace(0, max(0, expected - 1), config.samples).round().astype(int)).tolist())


class _FrameSink:
    """Segments batches of rectified frames and writes what each one gives: its row of the
    reward's terms, its mask PNG, its overlay (video frame), and the report's samples."""

    def __init__(self, config: MonitorConfig, out: pathlib.Path, segmenter, hom: WindowHomography,
                 regions, fps: float, video: OverlayVideo, sample_at: set[int]) -> None:
        self.config, self.out, self.segmenter, self.hom, self.regions = config, out, segmenter, hom, regions
        self.fps, self.video, self.sample_at = fps, video, sample_at
        self.masks_dir = out / "masks" if config.write_masks else None
        self.rows: list[dict] = []
        self.samples: list[pathlib.Path] = []
        self.panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]] = []
        self.seg_cpu = 0.0

    def write(self, batch: list[tuple[int, np.ndarray, np.ndarray]]) -> None:
        """``batch``: (source index, camera frame, rectified window) of each frame."""
        windows = np.stack([b[2] for b in batch])
        c0 = time.process_time()
        masks = np.asarray(self.segmenter.predict(windows), bool)
        self.seg_cpu += time.process_time() - c0
        terms_all = frame_terms(masks, self.regions, self.config.belt_speed, self.config.reward)
        for (src_idx, cam, window), mask, terms in zip(batch, masks, terms_all):
            k = len(self.rows)
            self.rows.append({"frame": k, "source_index": src_idx, "time_s": src_idx / self.fps,
                              "window_px": terms.window_px, "red_px": terms.red_px,
                              "outlier_px": terms.outlier_px, "share": terms.share,
                              "red_fraction": terms.red_fraction, "empty": terms.empty,
                              "branch": terms.branch, "reward": terms.reward})
            if self.masks_dir is not None:
                write_png(self.masks_dir / f"{k:05d}.png", mask)
            overlay = draw_overlay(cam, mask, self.hom, self.regions, terms, f"frame {k}")
            self.video.write(overlay)
            if k in self.sample_at:
                p = self.out / "samples" / f"frame_{k:05d}.png"
                write_png(p, overlay)
                self.samples.append(p)
                self.panels.append((f"frame {k}", overlay, window, mask))


def _segment_all(config: MonitorConfig, sink: _FrameSink) -> None:
    """Every frame of the source through the homography and, batch by batch, the sink; the
    overlay video is removed if this fails or the source gives no frames."""
    batch: list[tuple[int, np.ndarray, np.ndarray]] = []
    try:
        for src_idx, frame in frame_source(config.input, step=config.frame_step, max_frames=config.max_frames):
            batch.append((src_idx, frame, sink.hom.rectify(frame)))
            if len(batch) >= config.batch_size:
                sink.write(batch)
                batch = []
        if batch:
            sink.write(batch)
    except BaseException:
        sink.video.close(keep=False)
        raise
    if not sink.rows:
        sink.video.close(keep=False)
        raise ValueError(f"monitor.input {config.input!r} gave no frames")
    sink.video.close()


def _write_summary(config: MonitorConfig, out: pathlib.Path, sink: _FrameSink,
                   image_size: tuple[int, int]) -> MonitorResult:
    """terms.csv, reward.png, the Fig. 19 panel, report.html and summary.json; the result."""
    rows, panels = sink.rows, sink.panels
    write_terms_csv(out / "terms.csv", rows)
    plot_terms(out / "reward.png", rows, config.reward.red_threshold)
    if panels:
        figure19(out / "fig19_monitor.png", panels)
    result = MonitorResult(
        n_frames=len(rows), image_size=image_size, fps=float(sink.fps),
        mean_reward=float(np.mean([r["reward"] for r in rows])),
        branches=dict(Counter(r["branch"] for r in rows)),
        mean_share=float(np.mean([r["share"] for r in rows])),
        mean_red_fraction=float(np.mean([r["red_fraction"] for r in rows])),
        segmenter_ms_per_frame=1e3 * sink.seg_cpu / len(rows), masks_dir=sink.masks_dir,
        overlay_video=sink.video.path, terms_csv=out / "terms.csv", plot=out / "reward.png",
        report=out / "report.html", summary=out / "summary.json", samples=tuple(sink.samples),
        figure=out / "fig19_monitor.png" if panels else None)
    summary = {"input": config.input, "checkpoint": config.checkpoint, "frames": len(rows),
               "image_size (h, w)": list(result.image_size), "fps": result.fps,
               "window_corners": [list(c) for c in config.window_corners], "belt_speed": config.belt_speed,
               "mean R": round(result.mean_reward, 4), "branches": result.branches,
               "mean share": round(result.mean_share, 4), "mean red-region share": round(result.mean_red_fraction, 4),
               "segmenter CPU ms per frame": round(result.segmenter_ms_per_frame, 2)}
    write_report(out / "report.html", summary, [str(p.relative_to(out)) for p in sink.samples]
                 + (["fig19_monitor.png"] if panels else []), "reward.png")
    write_text_atomic(out / "summary.json", json.dumps(result.to_dict(), indent=1))
    return result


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
    fps = config.fps or info.fps or 10.0
    video = OverlayVideo(out / ("overlay.mp4" if config.codec == "mp4v" else "overlay.avi"),
                         config.codec, fps, config.overlay_max_width)
    sink = _FrameSink(config, out, segmenter, WindowHomography(config.window_corners, width, height),
                      regions_for_mask(config.geometry, (height, width)), fps, video,
                      _sample_indices(config, info.n_frames))
    _segment_all(config, sink)
    return _write_summary(config, out, sink, (height, width))
