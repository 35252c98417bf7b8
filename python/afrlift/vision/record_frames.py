"""A record's window frames as camera images and masks (Algorithm 2), cached on disk.

* :class:`RenderSpec`: how frames become images (size, sprite bank, style, seed); all of it is
  part of the masks' key.
* :class:`RecordRenderer`: every frame of a record rendered by the compositor (seeded by the
  record's key): images and ground-truth masks.
* :class:`RecordMasks` ``(record) -> [mask (H, W) bool]``: the compositor's ground truth or the
  trained Segmenter's prediction on the rendered images. Sprite bank, compositor and network
  are built lazily in each worker process (never pickled); masks are cached as
  ``<cache_dir>/<key>/<record key>.npz`` by content (record key + everything that determines
  the images and the network), so a rerun or a reward sweep segments nothing.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass, field

import numpy as np

from afrlift._cache_files import read_or_missing
from afrlift.elevator import RunRecord
from afrlift.hashing import content_key, sha256_file
from afrlift.validation import require, require_choice
from afrlift.vision.frame_style import STYLE_VERSION, StyleRanges
from afrlift.vision.mask_files import read_masks, write_masks

RENDER_STYLES = ("training", "shifted")
"""The styles a :class:`RenderSpec` names: each the :class:`StyleRanges` constructor of that name."""


@dataclass(frozen=True)
class RenderSpec:
    """How a record's frames become camera images (all of it is part of the masks' key)."""

    width: int
    height: int
    sprites_per_material: int
    sprite_seed: int
    sprite_cache: str
    photos: tuple = ()
    """(material, folder) pairs of the user's own photos; empty = procedural sprites."""
    style: str = "training"
    """One of :data:`RENDER_STYLES`."""
    seed: int = 0

    def key_dict(self) -> dict:
        return {"w": self.width, "h": self.height, "sprites": self.sprites_per_material,
                "sprite_seed": self.sprite_seed, "photos": list(self.photos), "style": self.style,
                "seed": self.seed, "style_version": STYLE_VERSION,
                "ranges": self.ranges().to_dict(), "v": 1}

    def ranges(self) -> StyleRanges:
        """The :class:`StyleRanges` that :attr:`style` names (part of the key, so that a change
        of the ranges renders anew)."""
        require_choice("RenderSpec", "style", self.style, RENDER_STYLES)
        return getattr(StyleRanges, self.style)()

    def bank(self):
        from afrlift.vision import folder_sprite_bank, procedural_sprite_bank
        if self.photos:
            return folder_sprite_bank(dict(self.photos))
        return procedural_sprite_bank(self.sprites_per_material, seed=self.sprite_seed,
                                      cache_dir=self.sprite_cache)


class RecordRenderer:
    """Renders every frame of a record (seeded by the record's key): images and truth masks."""

    def __init__(self, spec: RenderSpec) -> None:
        self.spec = spec
        self._bank = None
        self._comps: dict = {}

    def __getstate__(self):
        return {"spec": self.spec}

    def __setstate__(self, state):
        self.__init__(state["spec"])

    def render(self, record: RunRecord, frame_ids=None) -> tuple[list[np.ndarray], list[np.ndarray]]:
        from afrlift.vision import Compositor, WindowCamera
        if self._bank is None:
            self._bank = self.spec.bank()
        comp = self._comps.get(record.window)
        if comp is None:
            comp = self._comps[record.window] = Compositor(
                WindowCamera(record.window, self.spec.width, self.spec.height), self._bank)
        style = self.spec.ranges()
        ids = range(len(record.frames)) if frame_ids is None else frame_ids
        images, masks = [], []
        for k in ids:
            rng = np.random.default_rng([self.spec.seed, int(str(record.key or "0")[:12] or "0", 16), k])
            img, m = comp.render(record.frames[k], style.sample(rng), rng)
            images.append(img)
            masks.append(m)
        return images, masks


@dataclass
class RecordMasks:
    """``masks(record) -> list of (H, W) bool``, picklable for A3C's worker processes.

    ``source``: 'segmenter' (``checkpoint`` is the trained network's best.pt) or 'truth'.
    ``cache_dir``: masks are kept there as ``<key>/<record key>.npz``.
    """

    source: str
    render: RenderSpec
    cache_dir: str
    checkpoint: str = ""
    checkpoint_sha256: str = ""
    num_threads: int = 1
    _renderer: object = field(default=None, repr=False, compare=False)
    _segmenter: object = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        require(self.source in ("segmenter", "truth"), "RecordMasks", "source", self.source, "'segmenter', 'truth'")
        if self.source == "segmenter" and not self.checkpoint:
            raise ValueError("RecordMasks.source = 'segmenter' needs a checkpoint path")
        if self.source == "segmenter" and not self.checkpoint_sha256:
            self.checkpoint_sha256 = sha256_file(self.checkpoint)

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_renderer"] = d["_segmenter"] = None
        return d

    @property
    def key(self) -> str:
        return content_key({"source": self.source, "render": self.render.key_dict(),
                            "net": self.checkpoint_sha256 if self.source == "segmenter" else ""})

    def _path(self, record: RunRecord) -> pathlib.Path:
        return pathlib.Path(self.cache_dir) / self.key / f"{record.key}.npz"

    def images_and_truth(self, record: RunRecord):
        if self._renderer is None:
            self._renderer = RecordRenderer(self.render)
        return self._renderer.render(record)

    def predict(self, images: list[np.ndarray]) -> list[np.ndarray]:
        if self._segmenter is None:
            from afrlift.vision import Segmenter
            self._segmenter = Segmenter.from_checkpoint(self.checkpoint, num_threads=self.num_threads)
        return list(self._segmenter.predict(np.stack(images))) if images else []

    def __call__(self, record: RunRecord) -> list[np.ndarray]:
        p = self._path(record)
        cached = read_or_missing(p, read_masks, "mask cache") if record.key else None
        if cached is not None:
            return cached
        images, truth = self.images_and_truth(record)
        masks = truth if self.source == "truth" else self.predict(images)
        if record.key:
            arr = np.stack(masks) if masks else np.zeros((0, self.render.height, self.render.width), bool)
            p.parent.mkdir(parents=True, exist_ok=True)
            write_masks(p, arr)
        return [np.asarray(m, bool) for m in masks]
