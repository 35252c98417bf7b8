"""A bank of sprites per material, cached on disk as PNG files plus an index with hashes.

Layout of a bank folder::

    bank.json                       {"version", "source", "materials": {name: [{rgba, mask, sha256...}]}}
    <material>/00000.png            RGBA sprite (RGB + alpha)
    <material>/00000_mask.png       its contour mask (0/255)

A bank is written into a temporary folder and renamed into place, so a half-written bank is
never seen; loading checks every file's hash and names the ones that are missing or corrupt.
"""
from __future__ import annotations

import hashlib
import json
import os
import pathlib
import shutil
import tempfile
from dataclasses import dataclass, field


from afrlift._cache_files import read_or_missing
from afrlift.validation import require_number
from afrlift.vision._files import read_png, read_versioned_json, sha256_file, write_png
from afrlift.vision.procedural_photos import MATERIALS, procedural_photos
from afrlift.vision.sprites import SeparationParams, Sprite, separate_background

BANK_VERSION = 1
PROCEDURAL_GENERATOR_VERSION = 2  # bump when procedural_photos changes what it draws


class SpriteBankError(ValueError):
    """A sprite bank folder that is missing files, corrupt, or of another version."""


@dataclass
class SpriteBank:
    """Sprites per material name (``{"wood": [Sprite, ...], "paper": [...]}``) and a
    description of where they came from (``source``, JSON-serialisable)."""

    sprites: dict[str, list[Sprite]]
    source: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, lst in self.sprites.items():
            if not lst:
                raise ValueError(f"SpriteBank.sprites[{name!r}] is empty; every material needs sprites")

    @property
    def materials(self) -> tuple[str, ...]:
        return tuple(self.sprites)

    def __len__(self) -> int:
        return sum(len(v) for v in self.sprites.values())

    def save(self, folder: str | os.PathLike) -> None:
        """Write the bank to ``folder`` (which must not exist yet) atomically."""
        folder = pathlib.Path(folder)
        if folder.exists():
            raise FileExistsError(f"sprite bank folder {str(folder)!r} exists already")
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
        try:
            index: dict = {"version": BANK_VERSION, "source": self.source, "materials": {}}
            for name, lst in self.sprites.items():
                entries = []
                for k, s in enumerate(lst):
                    rgba, mask = f"{name}/{k:05d}.png", f"{name}/{k:05d}_mask.png"
                    entries.append({"rgba": rgba, "rgba_sha256": write_png(tmp / rgba, s.rgba),
                                    "mask": mask, "mask_sha256": write_png(tmp / mask, s.mask)})
                index["materials"][name] = entries
            (tmp / "bank.json").write_text(json.dumps(index, indent=1))
            os.replace(tmp, folder)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)

    @classmethod
    def load(cls, folder: str | os.PathLike) -> "SpriteBank":
        """Read a bank written by :meth:`save`, verifying every file's SHA-256."""
        folder = pathlib.Path(folder)
        index = read_versioned_json(folder / "bank.json", BANK_VERSION, "sprite bank", SpriteBankError)
        bad: list[str] = []
        sprites: dict[str, list[Sprite]] = {}
        for name, entries in index["materials"].items():
            lst = []
            for e in entries:
                ok = True
                for key in ("rgba", "mask"):
                    p = folder / e[key]
                    if not p.is_file():
                        bad.append(f"{e[key]} (missing)"); ok = False
                    elif sha256_file(p) != e[f"{key}_sha256"]:
                        bad.append(f"{e[key]} (corrupt: hash mismatch)"); ok = False
                if ok:
                    rgba, mask = read_png(folder / e["rgba"], "rgba"), read_png(folder / e["mask"], "grey")
                    lst.append(Sprite(rgba=rgba, mask=mask > 127))
            sprites[name] = lst
        if bad:
            raise SpriteBankError(f"sprite bank {str(folder)!r}: {len(bad)} bad files: " + ", ".join(bad))
        return cls(sprites=sprites, source=index.get("source", {}))


def procedural_sprite_bank(n_per_material: int = 300, seed: int = 0, *,
                           materials: tuple[str, ...] = MATERIALS, photo_size: int = 192,
                           params: SeparationParams = SeparationParams(),
                           cache_dir: str | os.PathLike | None = None) -> SpriteBank:
    """Procedural photos of each material run through Algorithm 1.

    With ``cache_dir`` the bank is stored under a folder named by a hash of everything that
    determines it and reused from there on the next call (PNG files, verified on load)."""
    require_number("", "n_per_material", n_per_material, 1, 100_000, integer=True)
    require_number("", "seed", seed, 0, None, integer=True)
    source = {"kind": "procedural", "generator_version": PROCEDURAL_GENERATOR_VERSION,
              "n_per_material": int(n_per_material), "seed": int(seed),
              "materials": list(materials), "photo_size": int(photo_size), "params": params.to_dict()}
    folder = None
    if cache_dir is not None:
        key = hashlib.sha256(json.dumps(source, sort_keys=True).encode()).hexdigest()[:16]
        folder = pathlib.Path(cache_dir) / f"sprites-{key}"
        cached = read_or_missing(folder, SpriteBank.load, "sprite bank")
        if cached is not None:
            return cached
    sprites = {m: [separate_background(p.image, params)
                   for p in procedural_photos(m, n_per_material, seed, photo_size)] for m in materials}
    bank = SpriteBank(sprites=sprites, source=source)
    if folder is not None:
        try:
            bank.save(folder)
        except (FileExistsError, OSError):
            if not folder.is_dir():  # lost a race to another process: theirs is as good
                raise
    return bank


def folder_sprite_bank(folders: dict[str, str | os.PathLike], params: SeparationParams | None = None,
                       *, auto_background: bool = False) -> SpriteBank:
    """A bank from the user's own photos: ``{"wood": "photos/wood", "paper": ...}``."""
    from afrlift.vision.sprites import sprites_from_folder
    sprites = {m: sprites_from_folder(f, params, auto_background=auto_background) for m, f in folders.items()}
    return SpriteBank(sprites=sprites, source={"kind": "photos",
                                               "folders": {m: os.fspath(f) for m, f in folders.items()}})
