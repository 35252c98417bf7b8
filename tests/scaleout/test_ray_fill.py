"""fill.backend=ray on a real two-node Ray cluster: the store it fills is the local pool's,
key for key and record for record; a node killed mid-fill loses nothing; an interrupted fill
completes on a rerun; bad settings fail with the parameter named."""
from __future__ import annotations

import json
import time

import pytest

from afrlift.elevator import OutcomeStore
from afrlift.elevator.ray_runner import MeasureOnNode, simulate_on_ray

import orchestrator.schema  # noqa: F401  (registers config_schema)
from orchestrator import run

from scaleout_fixtures import (ROOT, SWEEP, assert_same_store, compose_sweep as _cfg,  # noqa: F401
                               local_store, ray_cluster, tiny_requests)
from scaleout_helpers import TracedMeasure, always_fails

# The cluster tests are slow: a two-node cluster starts in ~10 s idle, ~40 s on a loaded box.
slow = pytest.mark.slow


def _fill(root, requests, simulate=None, **kw) -> int:
    store = OutcomeStore(root)
    n = 0
    for req, record in simulate_on_ray(requests, simulate or MeasureOnNode(str(store.fill_dir)), **kw):
        store.put_new(req, record)
        n += 1
    return n


@slow
def test_ray_fill_gives_the_local_pools_store_key_for_key(ray_cluster, local_store, tmp_path):
    requests = tiny_requests()
    assert _fill(tmp_path, requests) == len(requests)
    assert_same_store(local_store, tmp_path)
    # run on both nodes (each attempt waits until both have one): the result does not depend on
    # where a record was simulated
    trace = tmp_path / "trace"
    trace.mkdir()
    _fill(tmp_path / "again", requests, TracedMeasure(str(trace), str(tmp_path / "fills2"), nodes=2))
    nodes = {p.name.split(".")[1] for p in trace.glob("*.done")}
    assert len(nodes) == 2
    assert_same_store(local_store, tmp_path / "again")


@slow
def test_an_interrupted_fill_completes_on_a_rerun(ray_cluster, local_store, tmp_path):
    requests = tiny_requests()
    store = OutcomeStore(tmp_path)
    runs = simulate_on_ray(requests, MeasureOnNode(str(store.fill_dir)))
    for k, (req, record) in zip(range(2), runs):
        store.put_new(req, record)
    runs.close()                              # the driver stops: pending tasks are cancelled
    assert len(store.keys()) == 2
    missing = [r for r in requests if r not in store]
    assert _fill(tmp_path, missing) == len(requests) - 2
    assert_same_store(local_store, tmp_path)


@slow
def test_killing_a_node_mid_fill_loses_nothing(ray_cluster, local_store, tmp_path):
    import ray
    cluster, worker = ray_cluster
    trace = tmp_path / "trace"
    trace.mkdir()
    requests = tiny_requests()
    store = OutcomeStore(tmp_path / "store")
    runs = simulate_on_ray(requests, TracedMeasure(str(trace), str(tmp_path / "fills"), 2.0),
                           max_retries=3)
    worker_id = worker.node_id
    got = []
    req, record = next(runs)
    store.put_new(req, record)
    got.append(req)
    deadline = time.monotonic() + 120
    while not list(trace.glob(f"*.{worker_id}.*.start")) or \
            all(p.with_suffix(".done").exists() for p in trace.glob(f"*.{worker_id}.*.start")):
        assert time.monotonic() < deadline, "no task ever ran on the second node"
        time.sleep(0.05)
    in_flight = {p.name.split(".")[0] for p in trace.glob(f"*.{worker_id}.*.start")
                 if not p.with_suffix(".done").exists()}
    cluster.remove_node(worker, allow_graceful=False)
    for req, record in runs:
        store.put_new(req, record)
        got.append(req)
    assert sorted(r.key() for r in got) == sorted(r.key() for r in requests)
    assert_same_store(local_store, store.root)
    # the task killed with its node was run again elsewhere and its record is in the store
    assert in_flight
    for k in in_flight:
        assert any(p.name.startswith(k) and worker_id not in p.name for p in trace.glob("*.done"))
    # give the cluster its second node back for the tests after this one
    ray_cluster[0].add_node(num_cpus=1, object_store_memory=80 * 1024 ** 2, node_ip_address="127.0.0.1")
    # the GCS marks the removed node dead once its health checks fail, which a loaded machine
    # delays: wait for it rather than count the nodes at once
    deadline = time.monotonic() + 120
    while sum(n["Alive"] for n in ray.nodes()) != 2:
        assert time.monotonic() < deadline, f"alive nodes: {sum(n['Alive'] for n in ray.nodes())}, expected 2"
        time.sleep(0.2)


@slow
def test_a_failing_measurement_names_the_request_after_its_retries(ray_cluster, tmp_path):
    bad = tiny_requests([1.0])[0]
    with pytest.raises(RuntimeError, match=f"{bad.key()}.*after 1 retries"):
        list(simulate_on_ray([bad], always_fails, max_retries=1))


@pytest.mark.parametrize("kw, match", [
    ({"address": 5}, "fill.ray_address"),
    ({"cpus_per_task": 0}, "cpus_per_task"),
    ({"max_retries": -1}, "max_retries"),
])
def test_bad_settings_name_the_parameter(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        list(simulate_on_ray(tiny_requests([1.0]), **kw))


# ---- through the orchestrator ------------------------------------------------------------
@slow
def test_fill_backend_ray_fills_the_store_the_local_backend_fills(ray_cluster, tmp_path):
    cluster, _ = ray_cluster
    run(_cfg([*SWEEP, f"paths.cache_dir={tmp_path / 'local'}"]), out_dir=tmp_path / "out_local",
        base_dir=ROOT)
    run(_cfg([*SWEEP, f"paths.cache_dir={tmp_path / 'ray'}", "fill.backend=ray",
              f"fill.ray_address={cluster.address}"]), out_dir=tmp_path / "out_ray", base_dir=ROOT)
    m = json.loads((tmp_path / "out_ray" / "metrics.json").read_text())["stages"]["fill"]
    assert m["simulated"] == 3 and m["cached"] == 0
    assert_same_store(tmp_path / "local" / "outcomes", tmp_path / "ray" / "outcomes")


