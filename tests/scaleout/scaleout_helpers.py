"""Callables the scale-out tests send to Ray workers (importable there: the cluster's processes
get this folder on their PYTHONPATH)."""
from __future__ import annotations

import os
import pathlib
import time
from dataclasses import dataclass

from afrlift.elevator import MeasurementRequest
from afrlift.elevator.ray_runner import MeasureOnNode


@dataclass(frozen=True)
class TracedMeasure:
    """``MeasureOnNode`` that marks where each attempt started and ended (a file per attempt in
    ``trace``, on this one machine) and holds ``hold_s`` before simulating, so a test can kill
    a node while one of its tasks is in flight. With ``nodes`` > 1 an attempt also waits (up to
    ``wait_s``) until attempts have started on that many nodes: with one CPU a node, the first
    node's task holds its CPU, so Ray must place others elsewhere however slowly the second
    node's worker starts. The record itself is the real one."""

    trace: str
    fill_cache: str
    hold_s: float = 0.0
    nodes: int = 1
    wait_s: float = 180.0

    def __call__(self, request: MeasurementRequest):
        import ray
        node = ray.get_runtime_context().get_node_id()
        stem = f"{request.key()}.{node}.{os.getpid()}"
        trace = pathlib.Path(self.trace)
        (trace / f"{stem}.start").write_text("")
        deadline = time.monotonic() + self.wait_s
        while len({p.name.split(".")[1] for p in trace.glob("*.start")}) < self.nodes \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(self.hold_s)
        record = MeasureOnNode(self.fill_cache)(request)
        (pathlib.Path(self.trace) / f"{stem}.done").write_text("")
        return record


def always_fails(request):
    raise ValueError("the DEM refused this request")
