"""Run records persist atomically and reject bad files; the store keys, caches and locks."""
import multiprocessing as mp
import os
import pathlib
import time

import numpy as np
import pytest

from afrlift.elevator import (MeasurementRequest, OutcomeStore, RecordError, RunRecord,
                              SceneConfig, WindowFrame)
from afrlift.elevator.geometry import window_geometry


def _record(req: MeasurementRequest, tag: float = 1.0) -> RunRecord:
    f = WindowFrame(u=np.array([0.1, 0.2]), w=np.array([0.3, 0.1]), depth=np.array([0.01, 0.05]),
                    radius=np.array([0.005, 0.03]), vu=np.zeros(2), vw=-np.ones(2),
                    material=req.material.name, bucket=0, phase=0.5, time=0.7)
    n = req.scene.buckets_measured
    return RunRecord(speed=req.speed, inlet_mass=np.full(n, 0.3), outlet_mass=np.full(n, 0.2 * tag),
                     fallback_mass=np.full(n, 0.1), hood_mass=np.zeros(n), frames=[f],
                     window=window_geometry(req.scene), config=req.to_dict(), key=req.key(),
                     extra={"residual_mass": [0.0] * n})


def test_record_round_trips_through_npz(tmp_path):
    req = MeasurementRequest(speed=1.3)
    rec = _record(req)
    rec.save(tmp_path / "r.npz")
    back = RunRecord.load(tmp_path / "r.npz")
    assert back.outlet_share == pytest.approx(2 / 3)
    assert np.array_equal(back.frames[0].radius, rec.frames[0].radius)
    assert MeasurementRequest.from_dict(back.config) == req


def test_corrupt_and_foreign_version_records_are_rejected(tmp_path):
    p = tmp_path / "bad.npz"
    p.write_bytes(b"not a zip file")
    with pytest.raises(RecordError, match="corrupt"):
        RunRecord.load(p)
    import dataclasses
    rec = dataclasses.replace(_record(MeasurementRequest()), version=99)
    rec.save(tmp_path / "v.npz")
    with pytest.raises(RecordError, match="version 99"):
        RunRecord.load(tmp_path / "v.npz")


def test_key_is_stable_and_changes_with_every_input():
    a = MeasurementRequest(speed=1.0)
    assert a.key() == MeasurementRequest(speed=1.0).key()
    assert len(a.key()) == 32
    others = [a.with_speed(1.1), MeasurementRequest(speed=1.0, seed=1),
              MeasurementRequest(speed=1.0, scene=SceneConfig(pitch=0.35))]
    assert len({a.key(), *[o.key() for o in others]}) == 4
    assert MeasurementRequest.from_dict(a.to_dict()).key() == a.key()


def test_second_identical_request_costs_no_simulation(tmp_path):
    calls = []
    store = OutcomeStore(tmp_path, runner=lambda r: calls.append(r) or _record(r))
    req = MeasurementRequest(speed=0.8)
    r1 = store.get_or_run(req)
    r2 = store.get_or_run(req)
    r3 = OutcomeStore(tmp_path, runner=lambda r: calls.append(r) or _record(r)).get_or_run(req)
    assert len(calls) == 1 and store.runs == 1
    assert r1.outlet_share == r2.outlet_share == r3.outlet_share
    assert store.keys() == [req.key()]


def test_corrupt_stored_record_is_measured_again(tmp_path):
    calls = []
    store = OutcomeStore(tmp_path, runner=lambda r: calls.append(r) or _record(r))
    req = MeasurementRequest(speed=0.8)
    store.get_or_run(req)
    store.path(req.key()).write_bytes(b"garbage")
    store.get_or_run(req)
    assert len(calls) == 2


def _slow_runner(req):
    with open(os.environ["AFR_RUN_LOG"], "a") as fh:
        fh.write(f"{os.getpid()}\n")
    time.sleep(0.5)
    return _record(req)


def _worker(root, speed):
    store = OutcomeStore(root, runner=_slow_runner)
    return store.get_or_run(MeasurementRequest(speed=speed)).key


def test_processes_sharing_a_store_simulate_each_request_once(tmp_path, monkeypatch):
    log = tmp_path / "runs.log"
    monkeypatch.setenv("AFR_RUN_LOG", str(log))
    ctx = mp.get_context("fork")
    with ctx.Pool(4) as pool:
        keys = pool.starmap(_worker, [(str(tmp_path / "s"), v) for v in (1.0, 1.0, 1.0, 1.5, 1.5, 1.0)])
    assert len(set(keys)) == 2
    assert len(log.read_text().split()) == 2
    assert not list((tmp_path / "s" / "records").glob("*.tmp"))
