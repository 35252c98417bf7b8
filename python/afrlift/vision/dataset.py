"""Segmentation datasets on disk: PNG images + PNG masks + a manifest with SHA-256 hashes.

Layout of a dataset folder::

    manifest.json     {"version", "name", "width", "height", "seed", "style", "sprites",
                       "items": [{"id", "image", "mask", "image_sha256", "mask_sha256",
                                  "split", "material", "phase", "n_particles", "coverage"}]}
    images/00000.png  uint8 RGB frame
    masks/00000.png   its ground truth (0 / 255)

Frames come from any iterable of ``(WindowFrame, WindowGeometry)`` (run records of the
outcome store, or the vision tests' stand-in ballistic frames). Item k is rendered
from ``numpy.random.default_rng([seed, k])``, so a dataset is reproducible item by item.
The train/test split is a seeded permutation (80/20 by default). Every file, and the manifest
last, is written to a temporary name and renamed; loading verifies every hash and reports the
missing or corrupt files by name.
"""
from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from afrlift._atomic import write_text_atomic
from afrlift.elevator.frames import WindowFrame, WindowGeometry
from afrlift.validation import require_choice, require_number
from afrlift.vision._files import read_png, read_versioned_json, sha256_file, write_png
from afrlift.vision.camera import WindowCamera
from afrlift.vision.compositor import Compositor
from afrlift.vision.frame_style import StyleRanges
from afrlift.vision.preprocess import median_filtered
from afrlift.vision.sprite_bank import SpriteBank

DATASET_VERSION = 1
SPLITS = ("train", "test")


class DatasetError(ValueError):
    """A dataset folder with missing or corrupt files, or an unreadable manifest."""


@dataclass(frozen=True)
class Manifest:
    """A loaded (and verified) dataset manifest; ``root`` is the dataset folder."""

    root: pathlib.Path
    data: dict

    @property
    def width(self) -> int:
        return int(self.data["width"])

    @property
    def height(self) -> int:
        return int(self.data["height"])

    def items(self, split: str | None = None) -> list[dict]:
        if split is not None:
            require_choice("", "split", split, SPLITS)
        return [it for it in self.data["items"] if split is None or it["split"] == split]


def split_ids(n: int, test_fraction: float, seed: int) -> np.ndarray:
    """A deterministic split of n items: array of "train"/"test" labels, round(n * test_fraction)
    of them "test", chosen by a permutation seeded with ``seed``."""
    require_number("", "test_fraction", test_fraction, 0.0, 1.0)
    perm = np.random.default_rng([seed, 1]).permutation(n)
    n_test = int(round(n * test_fraction))
    labels = np.full(n, "train", dtype=object)
    labels[perm[:n_test]] = "test"
    return labels


def build_dataset(frames: Iterable[tuple[WindowFrame, WindowGeometry]], out_dir: str | os.PathLike, *,
                  bank: SpriteBank, width: int, height: int, seed: int,
                  style: StyleRanges = StyleRanges.training(), test_fraction: float = 0.2,
                  name: str = "synthetic", progress: bool = False) -> Manifest:
    """Render every frame (Algorithm 2) and write the dataset to ``out_dir`` (which must not hold
    a manifest yet). ``width`` × ``height``: image size in pixels. Returns the manifest."""
    out = pathlib.Path(out_dir)
    require_number("", "width", width, 8, 8192, integer=True)
    require_number("", "height", height, 8, 8192, integer=True)
    require_number("", "seed", seed, 0, None, integer=True)
    require_number("", "test_fraction", test_fraction, 0.0, 1.0)
    if (out / "manifest.json").exists():
        raise FileExistsError(f"dataset {str(out)!r} exists already (manifest.json present)")
    frames = list(frames)
    if not frames:
        raise ValueError("frames is empty: a dataset needs at least one (WindowFrame, WindowGeometry)")
    labels = split_ids(len(frames), test_fraction, seed)
    compositors: dict[WindowGeometry, Compositor] = {}
    items = []
    it = enumerate(frames)
    if progress:
        from tqdm import tqdm
        it = tqdm(it, total=len(frames), desc=f"render {name}")
    for k, (frame, geom) in it:
        comp = compositors.get(geom)
        if comp is None:
            comp = compositors[geom] = Compositor(WindowCamera(geom, width, height), bank)
        rng = np.random.default_rng([seed, k])
        fstyle = style.sample(rng)
        image, mask = comp.render(frame, fstyle, rng)
        img_rel, mask_rel = f"images/{k:05d}.png", f"masks/{k:05d}.png"
        items.append({"id": k, "image": img_rel, "mask": mask_rel,
                      "image_sha256": write_png(out / img_rel, image),
                      "mask_sha256": write_png(out / mask_rel, mask),
                      "split": str(labels[k]), "material": frame.material, "phase": frame.phase,
                      "n_particles": len(frame), "coverage": float(mask.mean()),
                      "style": fstyle.to_dict()})
    data = {"version": DATASET_VERSION, "name": name, "width": int(width), "height": int(height),
            "seed": int(seed), "test_fraction": float(test_fraction), "style": _style_dict(style),
            "sprites": bank.source, "items": items}
    write_text_atomic(out / "manifest.json", json.dumps(data, indent=1))
    return Manifest(root=out, data=data)


def _style_dict(style: StyleRanges) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in style.__dict__.items()}


def load_manifest(root: str | os.PathLike, *, verify: bool = True) -> Manifest:
    """Read ``root/manifest.json``; with ``verify`` check that every image and mask exists and
    has its recorded SHA-256. Raises :class:`DatasetError` naming every bad file."""
    root = pathlib.Path(root)
    data = read_versioned_json(root / "manifest.json", DATASET_VERSION, "dataset", DatasetError)
    if verify:
        bad = []
        for it in data["items"]:
            for key in ("image", "mask"):
                p = root / it[key]
                if not p.is_file():
                    bad.append(f"{it[key]} (missing)")
                elif sha256_file(p) != it[f"{key}_sha256"]:
                    bad.append(f"{it[key]} (corrupt: SHA-256 mismatch)")
        if bad:
            raise DatasetError(f"dataset {str(root)!r}: {len(bad)} bad files: " + ", ".join(bad))
    return Manifest(root=root, data=data)


def load_item(manifest: Manifest, item: dict) -> tuple[np.ndarray, np.ndarray]:
    """(image uint8 RGB (H, W, 3), mask bool (H, W)) of one manifest item."""
    img = read_png(manifest.root / item["image"], "rgb")
    mask = read_png(manifest.root / item["mask"], "grey")
    if img is None or mask is None:
        raise DatasetError(f"dataset {str(manifest.root)!r}: cannot decode {item['image']} or {item['mask']}")
    return img, mask > 127


def load_arrays(manifest: Manifest, split: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """All images (N, H, W, 3) uint8 and masks (N, H, W) bool of a split (None: all)."""
    pairs = [load_item(manifest, it) for it in manifest.items(split)]
    if not pairs:
        return (np.zeros((0, manifest.height, manifest.width, 3), np.uint8),
                np.zeros((0, manifest.height, manifest.width), bool))
    return np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs])


try:  # the torch Dataset is only defined where torch is installed
    import torch
    from torch.utils.data import Dataset as _TorchDataset
except ImportError:  # pragma: no cover
    torch = None
    _TorchDataset = object


class SegmentationDataset(_TorchDataset):
    """A split of a dataset folder as a torch Dataset with Table 1 preprocessing.

    Item i: (image float32 tensor (3, H, W) in [0, 1] after a median filter of
    ``median_ksize`` px, mask float32 tensor (1, H, W) of 0/1). The whole split is decoded
    and median-filtered once, into memory, as uint8 (``images`` (N, 3, H, W), ``masks``
    (N, 1, H, W)): a quarter of float32's memory (0.7 GB instead of 2.7 GB for the laptop's
    1150 frames at 320 x 608), scaled to [0, 1] per item or per batch
    (:func:`~afrlift.vision.preprocess.to_network_layout`), so the two CPU cores train instead
    of decoding PNGs.
    """

    def __init__(self, root: str | os.PathLike | Manifest, split: str, *, median_ksize: int = 3,
                 verify: bool = True) -> None:
        require_choice("", "split", split, SPLITS)
        self.manifest = root if isinstance(root, Manifest) else load_manifest(root, verify=verify)
        self.split = split
        self.median_ksize = median_ksize
        images, masks = load_arrays(self.manifest, split)
        h, w = self.manifest.height, self.manifest.width
        self.images = torch.from_numpy(np.ascontiguousarray(
            median_filtered(images, median_ksize).transpose(0, 3, 1, 2))) if len(images) else \
            torch.zeros((0, 3, h, w), dtype=torch.uint8)
        self.masks = torch.from_numpy(masks[:, None].astype(np.uint8))

    def __len__(self) -> int:
        return int(self.images.shape[0])

    def __getitem__(self, i: int):
        return self.images[i].to(torch.float32) / 255.0, self.masks[i].to(torch.float32)
