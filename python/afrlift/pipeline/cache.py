"""The pipeline's cache: one content-key scheme, build-once-and-rename, link-or-copy.

Everything a stage produces lives under ``root`` by kind and content key
(``root/vision/datasets/<key>``, ``root/vision/segmenter/<key>``, ``root/a3c/<key>``, masks
under ``root/masks``); run records live in the outcome store at ``store_root``. A key is
:func:`afrlift.hashing.content_key` of everything that determines the artifact, so a rerun
recomputes only what changed. An artifact is built under a temporary name and renamed into
place (a crash leaves no half-built directory behind), and copied into a run directory as a
hard link where the file system allows.
"""
from __future__ import annotations

import os
import pathlib
import shutil
from dataclasses import dataclass
from typing import Callable

from afrlift._cache_files import build_dir_once

from afrlift.elevator import OutcomeStore
from afrlift.hashing import content_key


@dataclass(frozen=True)
class Cache:
    """Where the pipeline keeps what it computed (``root``) and its run records (``store_root``)."""

    root: pathlib.Path
    store_root: pathlib.Path

    @staticmethod
    def key(obj) -> str:
        """The content key of a JSON-serialisable description of an artifact."""
        return content_key(obj)

    def dir(self, *kind: str) -> pathlib.Path:
        """The directory of one kind of artifact, e.g. ``dir("vision", "datasets")``."""
        return self.root.joinpath(*kind)

    @property
    def store(self) -> OutcomeStore:
        return OutcomeStore(self.store_root)


def build_once(root: pathlib.Path, build: Callable[[pathlib.Path], object],
               verify: Callable[[pathlib.Path], object], what: str = "cache folder") -> pathlib.Path:
    """A directory at ``root`` that ``verify`` accepts, else built by ``build`` under a
    temporary name and renamed into place, under a lock so that concurrent runs build it once
    (:func:`afrlift._cache_files.build_dir_once`: a rejected folder is moved aside, leftovers
    of killed builds are removed)."""
    return build_dir_once(root, build, verify, what)


def link_or_copy(src: pathlib.Path, dst: pathlib.Path) -> None:
    """Put a cached file into a run directory (a hard link where the file system allows)."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists():
        dst.unlink()
    try:
        os.link(src, dst)
    except OSError:
        shutil.copyfile(src, dst)
