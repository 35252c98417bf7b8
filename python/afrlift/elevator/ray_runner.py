"""Measurement requests simulated as Ray tasks, their records handed back to the caller.

``simulate_on_ray(requests, simulate, ...)`` submits one Ray task per request, each asking for
``cpus_per_task`` CPUs (the DEM threads of one record), and yields ``(request, record)`` pairs in
the order the tasks finish. The records travel back through Ray's object store to the driver,
which writes them into the outcome store: the nodes need no shared file system, and nothing a
node does can leave a half-written record. A task whose worker process or node dies is run
again by Ray (``max_retries``), and so is one that raised; a record already handed back is in
the driver's hands, so a lost node costs only the records it had in flight.

Ray is an optional dependency (``pip install afrlift[ray]``); this module imports it only when
called.
"""
from __future__ import annotations

import contextlib
import os
import traceback
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

from afrlift.elevator.record import RunRecord
from afrlift.elevator.request import MeasurementRequest
from afrlift.validation import require, require_number

Simulate = Callable[[MeasurementRequest], RunRecord]

LOOPBACK = "127.0.0.1"
DEFAULT_OBJECT_STORE_BYTES = 128 * 1024 ** 2
"""Object store of a Ray instance this module starts itself: records are small (frames of a few
thousand particles), so a small store leaves the memory to the simulations."""


class RayUnavailableError(ImportError):
    """Ray is not installed."""


def ray_available() -> bool:
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def _import_ray():
    try:
        import ray
    except ImportError as exc:
        raise RayUnavailableError("fill.backend='ray' needs Ray, which is not installed; "
                                  "install it with: pip install 'afrlift[ray]'") from exc
    return ray


@dataclass(frozen=True)
class MeasureOnNode:
    """The default ``simulate``: ``run_measurement`` with settled fills cached in ``fill_cache``
    on the node that runs the task (a node without the driver's file system makes its own)."""

    fill_cache: str | None = None

    def __call__(self, request: MeasurementRequest) -> RunRecord:
        from afrlift.elevator.measure import run_measurement
        return run_measurement(request, cache_dir=self.fill_cache)


def _simulate_task(simulate: Simulate, request: MeasurementRequest) -> RunRecord:
    try:
        return simulate(request)
    except Exception as exc:  # library exceptions need not pickle (DemError does not): send text
        raise RuntimeError(f"measurement {request.key()} at {request.speed} m/s failed on "
                           f"{os.uname().nodename}: {type(exc).__name__}: {exc}\n"
                           f"{traceback.format_exc()}") from None


LOCAL_ONLY_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


@contextlib.contextmanager
def _loopback_only(ray) -> Iterator[None]:
    """Keep a Ray instance started here on 127.0.0.1. Ray replaces a loopback address by the
    machine's routable one unless clusters are off (its setting for Windows and macOS, whose
    switch is ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``): a local instance serves this machine
    only, so it listens on the loopback address only. The setting is Ray's own module constant
    (read where the address is resolved) and its environment variable (inherited by the
    processes Ray starts), both restored afterwards."""
    from ray._private import ray_constants
    old_const, old_env = ray_constants.ENABLE_RAY_CLUSTER, os.environ.get(LOCAL_ONLY_ENV)
    ray_constants.ENABLE_RAY_CLUSTER = False
    os.environ[LOCAL_ONLY_ENV] = "0"
    try:
        yield
    finally:
        ray_constants.ENABLE_RAY_CLUSTER = old_const
        if old_env is None:
            os.environ.pop(LOCAL_ONLY_ENV, None)
        else:
            os.environ[LOCAL_ONLY_ENV] = old_env


def connect(address: str = "", num_cpus: int | None = None,
            object_store_memory: int | None = None) -> bool:
    """Connect to Ray unless already connected; True when this call started the connection
    (and so should end it). ``address``: ``'auto'`` (the cluster this node belongs to), a head's
    ``host:port`` or ``ray://host:port``, or ``''`` to start a Ray instance on this machine with
    ``num_cpus`` CPUs (default: all), listening on the loopback address only."""
    ray = _import_ray()
    if ray.is_initialized():
        return False
    kw = dict(include_dashboard=False, log_to_driver=False)
    if address:
        ray.init(address=address, **kw)
    else:
        with _loopback_only(ray):
            ray.init(num_cpus=num_cpus, _node_ip_address=LOOPBACK,
                     object_store_memory=object_store_memory or DEFAULT_OBJECT_STORE_BYTES, **kw)
    return True


def simulate_on_ray(requests: Iterable[MeasurementRequest], simulate: Simulate | None = None, *,
                    address: str = "", cpus_per_task: float = 1, max_retries: int = 3,
                    num_cpus: int | None = None, object_store_memory: int | None = None,
                    ) -> Iterator[tuple[MeasurementRequest, RunRecord]]:
    """Yield ``(request, simulate(request))`` for every request, each simulated as one Ray task.

    ``simulate`` must be picklable (a module-level function or a frozen dataclass such as
    :class:`MeasureOnNode`, the default). ``address``, ``num_cpus``, ``object_store_memory``:
    see :func:`connect` (ignored when Ray is already initialised in this process). A task that
    still fails after ``max_retries`` retries raises ``RuntimeError`` naming the request; the
    tasks still pending are cancelled then, and also when the caller stops iterating early.
    A Ray instance this call started is shut down when the iteration ends.
    """
    o = "simulate_on_ray"
    require(isinstance(address, str), o, "address", address,
            "a string (fill.ray_address: 'auto', a head's host:port or ray:// address, or '' "
            "to start a local Ray)")
    require_number(o, "cpus_per_task", cpus_per_task, 0, 1024, lo_open=True, sentence=False)
    require_number(o, "max_retries", max_retries, 0, 100, integer=True, sentence=False)
    requests = list(requests)
    if not requests:
        return
    ray = _import_ray()
    simulate = simulate if simulate is not None else MeasureOnNode()
    owned = connect(address, num_cpus, object_store_memory)
    pending: dict = {}
    try:
        task = ray.remote(num_cpus=cpus_per_task, max_retries=max_retries,
                          retry_exceptions=max_retries > 0)(_simulate_task)
        simulate_ref = ray.put(simulate)
        pending = {task.remote(simulate_ref, req): req for req in requests}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                req = pending.pop(ref)
                try:
                    record = ray.get(ref)
                except ray.exceptions.RayError as exc:
                    raise RuntimeError(f"measurement {req.key()} at {req.speed} m/s failed on Ray "
                                       f"after {max_retries} retries: {exc}") from None
                yield req, record
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if owned:
            ray.shutdown()
