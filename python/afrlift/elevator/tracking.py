"""Where each bucket's material goes: outlet (chute), fall-back, hood contact, residual.

The tracker follows particle ids sampled every probe. A particle is *outlet* when it vanishes
into the chute sink or is seen in the chute below the lip, too slow upward to fly back over it;
*fallback* when it vanishes into a casing sink or is seen below the
fall-back level, or below the chute lip with no upward speed left to fly over it, inside the
casing (the up-leg side of the lip: the article's red region); a vanished particle is put
in the sink nearest to where it was last seen. *hood* when it is ever seen
within its radius plus ``hood_zone`` of the hood (roof, or front wall above the lip) — a flag
beside its fate, not a fate. What is still unresolved at the end is *residual*.
"""
from __future__ import annotations

import numpy as np

from afrlift.elevator.geometry import HeadLayout

OPEN, OUTLET, FALLBACK = 0, 1, 2


def _box_distance(x: np.ndarray, z: np.ndarray, box) -> np.ndarray:
    x0, x1, z0, z1 = box
    dx = np.maximum(np.maximum(x0 - x, x - x1), 0.0)
    dz = np.maximum(np.maximum(z0 - z, z - z1), 0.0)
    return np.hypot(dx, dz)


class FateTracker:
    """Per-id fate bookkeeping for the particles assigned to measured buckets."""

    def __init__(self, layout: HeadLayout, n_buckets: int, fallback_level: float,
                 hood_zone: float = 0.015) -> None:
        self.layout = layout
        self.n_buckets = n_buckets
        self.fallback_level = fallback_level
        self.hood_zone = hood_zone
        self.ids = np.zeros(0, np.int64)
        self.bucket = np.zeros(0, np.int64)
        self.mass = np.zeros(0)
        self.fate = np.zeros(0, np.int8)
        self.hood = np.zeros(0, bool)
        self.last_x = np.zeros((0, 3))
        self.fate_time = np.zeros(0)

    def assign(self, ids, bucket: int, mass, x) -> None:
        """Start following ``ids`` (with masses [kg] and positions [m]) as bucket ``bucket``."""
        ids = np.asarray(ids, np.int64)
        new = ~np.isin(ids, self.ids)
        ids, mass, x = ids[new], np.asarray(mass)[new], np.asarray(x)[new]
        self.ids = np.concatenate([self.ids, ids])
        self.bucket = np.concatenate([self.bucket, np.full(ids.size, bucket, np.int64)])
        self.mass = np.concatenate([self.mass, mass])
        self.fate = np.concatenate([self.fate, np.zeros(ids.size, np.int8)])
        self.hood = np.concatenate([self.hood, np.zeros(ids.size, bool)])
        self.last_x = np.concatenate([self.last_x, x])
        self.fate_time = np.concatenate([self.fate_time, np.full(ids.size, np.nan)])

    def observe(self, atoms: dict, time: float) -> None:
        """Update from one ``extract_atoms()`` snapshot at ``time`` [s]."""
        if self.ids.size == 0:
            return
        order = np.argsort(atoms["id"])
        sid = atoms["id"][order]
        pos = np.searchsorted(sid, self.ids)
        pos_c = np.minimum(pos, max(sid.size - 1, 0))
        present = (sid.size > 0) & (sid[pos_c] == self.ids) if sid.size else np.zeros(self.ids.size, bool)
        open_ = self.fate == OPEN
        lay = self.layout
        # vanished: into which sink?
        gone = open_ & ~present
        if gone.any():
            lx = self.last_x[gone]
            d_chute = _box_distance(lx[:, 0], lx[:, 2], lay.chute_sink)
            d_back = _box_distance(lx[:, 0], lx[:, 2], lay.fallback_sink)
            fate = np.where(d_chute < d_back, OUTLET, FALLBACK).astype(np.int8)
            self.fate[gone] = fate
            self.fate_time[gone] = time
        idx = np.nonzero(present)[0]
        if idx.size:
            rows = order[pos_c[idx]]
            x = atoms["x"][rows]
            r = atoms["radius"][rows]
            self.last_x[idx] = x
            reach = r + self.hood_zone
            touch = (x[:, 2] >= lay.z_roof - reach) | (
                (x[:, 0] >= lay.x_front - reach) & (x[:, 2] > lay.z_lip))
            self.hood[idx] |= touch
            vz = np.maximum(atoms["v"][rows, 2], 0.0)
            apex = x[:, 2] + vz * vz / (2.0 * 9.81)  # highest it can still fly (no drag)
            below = (x[:, 2] < self.fallback_level) | (apex < lay.z_lip - r)
            fell = (self.fate[idx] == OPEN) & below & (x[:, 0] < lay.x_lip - r)
            self.fate[idx[fell]] = FALLBACK
            self.fate_time[idx[fell]] = time
            # in the chute below the lip, too slow upward to fly back over it: outlet (the
            # chute sink takes it a little later)
            chute = (self.fate[idx] == OPEN) & (apex < lay.z_lip - r) & (
                x[:, 0] > lay.x_lip + r) & (x[:, 0] < lay.x_front)
            self.fate[idx[chute]] = OUTLET
            self.fate_time[idx[chute]] = time

    @property
    def resolved_share(self) -> float:
        """Share of the followed mass that has a fate [-] (1.0 when nothing is followed)."""
        total = float(self.mass.sum())
        return 1.0 if total <= 0 else float(self.mass[self.fate != OPEN].sum()) / total

    @property
    def n_open(self) -> int:
        return int(np.count_nonzero(self.fate == OPEN))

    def per_bucket(self) -> dict[str, np.ndarray]:
        """Masses per bucket [kg]: inlet, outlet, fallback, hood, residual (each (n_buckets,))."""
        out = {}
        for name, sel in (("inlet", np.ones_like(self.hood)), ("outlet", self.fate == OUTLET),
                          ("fallback", self.fate == FALLBACK), ("hood", self.hood),
                          ("residual", self.fate == OPEN)):
            out[name] = np.bincount(self.bucket[sel], weights=self.mass[sel],
                                    minlength=self.n_buckets)[: self.n_buckets]
        return out
