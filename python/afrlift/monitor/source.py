"""Camera frames from anything OpenCV reads: a video file, a folder of images, a stream URL."""
from __future__ import annotations

import pathlib
from dataclasses import dataclass
from typing import Iterator

import cv2
import numpy as np

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


@dataclass(frozen=True)
class SourceInfo:
    """What a source says about itself: its kind ("folder", "video" or "stream"), frame rate
    (0 when it does not say) and frame count (0 when unknown)."""

    kind: str
    fps: float
    n_frames: int


def _is_url(s: str) -> bool:
    return "://" in s


def probe(source: str) -> SourceInfo:
    """Open ``source`` once and report its kind, frame rate and frame count; a missing file or
    a folder without images raises ValueError naming it."""
    path = pathlib.Path(source)
    if not _is_url(source) and path.is_dir():
        files = _image_files(path)
        return SourceInfo("folder", 0.0, len(files))
    if not _is_url(source) and not path.exists():
        raise ValueError(f"monitor.input {source!r} does not exist (a video file, a folder of "
                         "images or a stream URL such as rtsp://...)")
    cap = cv2.VideoCapture(source)
    try:
        if not cap.isOpened():
            raise ValueError(f"monitor.input {source!r}: OpenCV cannot open it as a video or stream")
        fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
    finally:
        cap.release()
    return SourceInfo("stream" if _is_url(source) else "video", fps if np.isfinite(fps) else 0.0, max(n, 0))


def _image_files(folder: pathlib.Path) -> list[pathlib.Path]:
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise ValueError(f"monitor.input {str(folder)!r} is a folder without images "
                         f"({', '.join(IMAGE_SUFFIXES)})")
    return files


def frame_source(source: str, *, step: int = 1, max_frames: int = 0) -> Iterator[tuple[int, np.ndarray]]:
    """(index in the source, uint8 RGB frame (H, W, 3)) of every ``step``-th frame, at most
    ``max_frames`` of them (0: all). A folder's images are read in name order; an image that
    cannot be decoded raises ValueError naming it."""
    if step < 1 or max_frames < 0:
        raise ValueError(f"step must be >= 1 and max_frames >= 0, got {step!r} and {max_frames!r}")
    info = probe(source)
    taken = 0
    if info.kind == "folder":
        for k, p in enumerate(_image_files(pathlib.Path(source))):
            if k % step:
                continue
            bgr = cv2.imread(str(p), cv2.IMREAD_COLOR)
            if bgr is None:
                raise ValueError(f"monitor.input: cannot decode the image {str(p)!r}")
            yield k, cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
            taken += 1
            if max_frames and taken >= max_frames:
                return
        return
    cap = cv2.VideoCapture(source)
    try:
        k = 0
        while True:
            ok, bgr = cap.read()
            if not ok:
                return
            if k % step == 0:
                yield k, cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
                taken += 1
                if max_frames and taken >= max_frames:
                    return
            k += 1
    finally:
        cap.release()
