"""An outcome store shared on a cluster: files honour the umask (so a group can share the
store), and two drivers filling the same store leave it consistent (the first record stored
for a key is the one every reader gets)."""
from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import stat

import numpy as np
import pytest

from afrlift._atomic import atomic_path, write_text_atomic
from afrlift.elevator import MeasurementRequest, OutcomeStore, RunRecord, WindowFrame
from afrlift.elevator.geometry import window_geometry


@contextlib.contextmanager
def _umask(mask: int):
    old = os.umask(mask)
    try:
        yield
    finally:
        os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def _record(req: MeasurementRequest, tag: float) -> RunRecord:
    """A record whose outlet mass carries ``tag``, to tell two writers' records apart."""
    f = WindowFrame(u=np.array([0.1]), w=np.array([0.3]), depth=np.array([0.01]),
                    radius=np.array([0.005]), vu=np.zeros(1), vw=-np.ones(1),
                    material=req.material.name, bucket=0, phase=0.5, time=0.7)
    n = req.scene.buckets_measured
    return RunRecord(speed=req.speed, inlet_mass=np.full(n, 1.0), outlet_mass=np.full(n, tag),
                     fallback_mass=np.full(n, 1.0 - tag), hood_mass=np.zeros(n), frames=[f],
                     window=window_geometry(req.scene), config=req.to_dict(), key=req.key())


@pytest.mark.parametrize("mask, expected", [(0o002, 0o664), (0o022, 0o644), (0o077, 0o600)])
def test_atomic_writes_get_the_permissions_the_umask_allows(tmp_path, mask, expected):
    with _umask(mask):
        write_text_atomic(tmp_path / "a.json", "{}")
        with atomic_path(tmp_path / "b.npz") as tmp, open(tmp, "wb") as fh:
            np.savez(fh, x=np.arange(3))
    assert _mode(tmp_path / "a.json") == expected
    assert _mode(tmp_path / "b.npz") == expected


def test_a_store_written_under_umask_002_is_readable_and_writable_by_the_group(tmp_path):
    req = MeasurementRequest(speed=1.2)
    with _umask(0o002):
        OutcomeStore(tmp_path / "store").put_new(req, _record(req, 0.4))
    root = tmp_path / "store"
    key = req.key()
    for f in (root / "records" / f"{key}.npz", root / "records" / f"{key}.json",
              root / "locks" / f"{key}.lock"):
        assert _mode(f) == 0o664, f
    for d in (root, root / "records", root / "locks"):
        assert _mode(d) == 0o775, d


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "r.json"
    write_text_atomic(target, "old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash mid-write")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_put_new_keeps_the_record_already_stored(tmp_path):
    req = MeasurementRequest(speed=0.9)
    store = OutcomeStore(tmp_path)
    first = store.put_new(req, _record(req, 0.25))
    second = store.put_new(req, _record(req, 0.75))
    assert first.m_o == second.m_o == 0.25
    assert store.get(req).m_o == 0.25


def _driver(root: str, speeds: list[float], tag: float) -> list[tuple[str, float]]:
    store = OutcomeStore(root)
    out = []
    for v in speeds:
        req = MeasurementRequest(speed=v)
        out.append((req.key(), store.put_new(req, _record(req, tag)).m_o))
    return out


def test_two_drivers_filling_one_store_agree_on_every_record(tmp_path):
    speeds = [round(0.5 + 0.1 * k, 1) for k in range(12)]
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        a, b = pool.starmap(_driver, [(str(tmp_path), speeds, 0.25), (str(tmp_path), speeds[::-1], 0.75)])
    store = OutcomeStore(tmp_path)
    assert len(store.keys()) == len(speeds)
    got_a, got_b = dict(a), dict(b)
    for key in store.keys():
        on_disk = RunRecord.load(store.path(key)).m_o
        assert on_disk in (0.25, 0.75)
        assert got_a[key] == got_b[key] == on_disk       # both drivers saw the stored record
    assert not list((tmp_path / "records").glob(".*.tmp"))
