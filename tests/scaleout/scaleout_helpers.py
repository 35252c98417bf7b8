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
    a node while one of its tasks is in flight. The record itself is the real one."""

    trace: str
    fill_cache: str
    hold_s: float = 0.0

    def __call__(self, request: MeasurementRequest):
        import ray
        node = ray.get_runtime_context().get_node_id()
        stem = f"{request.key()}.{node}.{os.getpid()}"
        (pathlib.Path(self.trace) / f"{stem}.start").write_text("")
        time.sleep(self.hold_s)
        record = MeasureOnNode(self.fill_cache)(request)
        (pathlib.Path(self.trace) / f"{stem}.done").write_text("")
        return record


def always_fails(request):
    raise ValueError("the DEM refused this request")
