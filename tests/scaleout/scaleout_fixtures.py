"""Shared fixtures of the scale-out tests (imported by the test modules that use them): tiny real measurement requests, a record comparison,
and a real two-node Ray cluster on the loopback address (skipped where Ray is not installed).

The requests are real DEM measurements of the article's wood at one bucket of a periodic slice
with a PSD of the two larger radii (10 spheres a bucket): about half a second each, so a test
can fill a store of several records on every backend and compare them bit for bit.
"""
from __future__ import annotations

import dataclasses
import os
import pathlib

import numpy as np
import pytest

from afrlift.elevator import MeasurementRequest, OutcomeStore, RunRecord

# Ray's cluster on the loopback address only: Ray resolves 127.0.0.1 to the machine's routable
# address unless clusters are "off" (its Windows/macOS switch); the processes it starts inherit it.
os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")

SPEEDS = (0.8, 1.1, 1.4, 1.7, 2.0, 1.25)
OBJECT_STORE_BYTES = 80 * 1024 ** 2


def tiny_requests(speeds=SPEEDS) -> list[MeasurementRequest]:
    base = MeasurementRequest()
    scene = dataclasses.replace(base.scene, buckets_measured=1, slice=True)
    psd = dataclasses.replace(base.psd, fractions=(0.55, 0.45, 0.0))
    return [dataclasses.replace(base, scene=scene, psd=psd, speed=v) for v in speeds]


def same_record(a: RunRecord, b: RunRecord) -> bool:
    """Equal in everything the simulation determines (all but the wall-clock seconds)."""
    if not all(np.array_equal(getattr(a, m), getattr(b, m)) for m in RunRecord.MASSES):
        return False
    if len(a.frames) != len(b.frames):
        return False
    for fa, fb in zip(a.frames, b.frames):
        if (fa.material, fa.bucket, fa.phase, fa.time) != (fb.material, fb.bucket, fb.phase, fb.time):
            return False
        if not all(np.array_equal(getattr(fa, n), getattr(fb, n)) for n in fa.ARRAYS):
            return False
    return (a.speed, a.key, a.config, a.sim_time, a.particle_steps, a.extra, a.window) == \
           (b.speed, b.key, b.config, b.sim_time, b.particle_steps, b.extra, b.window)


def assert_same_store(a_root, b_root) -> None:
    a, b = OutcomeStore(a_root), OutcomeStore(b_root)
    assert a.keys() == b.keys() and a.keys()
    for key in a.keys():
        ra, rb = RunRecord.load(a.path(key)), RunRecord.load(b.path(key))
        assert same_record(ra, rb), key
        ja = (a.root / "records" / f"{key}.json").read_text()
        assert ja == (b.root / "records" / f"{key}.json").read_text()


def fill_locally(root, requests) -> None:
    """The local pool's way: each process runs ``get_or_run`` on the shared store."""
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        list(pool.map(_get_or_run, [str(root)] * len(requests), requests))


def _get_or_run(root: str, request: MeasurementRequest) -> str:
    return OutcomeStore(root).get_or_run(request).key


@pytest.fixture(scope="session")
def local_store(tmp_path_factory) -> pathlib.Path:
    """The tiny requests filled by the local process pool (the reference store)."""
    root = tmp_path_factory.mktemp("local_store")
    fill_locally(root, tiny_requests())
    return root


@pytest.fixture(scope="session")
def ray_cluster():
    """A head and a second node (one CPU each, 80 MiB object stores, 127.0.0.1), this process
    connected as the driver; ``(cluster, worker_node)``. Stopped at the end of the session."""
    ray = pytest.importorskip("ray")
    from ray.cluster_utils import Cluster
    here = str(pathlib.Path(__file__).resolve().parent)   # the workers import scaleout_helpers
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
    node = dict(num_cpus=1, object_store_memory=OBJECT_STORE_BYTES, node_ip_address="127.0.0.1")
    cluster = Cluster(initialize_head=True, head_node_args=dict(node, include_dashboard=False))
    try:
        worker = cluster.add_node(**node)
        ray.init(address=cluster.address, log_to_driver=False)
        cluster.wait_for_nodes()
        yield cluster, worker
    finally:
        ray.shutdown()
        cluster.shutdown()


# ---- the orchestrator's fill on a tiny sweep ------------------------------------------------
ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ["+experiment=sweep", "progress=false", "stages=[fill,sweep]", "scene.buckets_measured=1",
         "psd.fractions=[0.55,0.45,0.0]", "sweep.speeds=[1.0,1.5,2.0]", "dem.threads=1"]


def compose_sweep(overrides):
    """The real conf/ composed with ``overrides`` (Hydra's compose API)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))
