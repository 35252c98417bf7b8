"""OutcomeStore: run records on disk, keyed by a hash of everything that determines them.

``get_or_run(request)`` returns the stored record for the request's key or runs the
measurement once and stores it. Several processes may share one store: a per-key lock file
(``fcntl.flock``) makes the second process wait for the first and then read its record instead
of simulating again; records are written to a temporary file and renamed into place, so a
reader never sees half a record. A corrupt record is moved aside and measured again.
"""
from __future__ import annotations

import fcntl
import json
import os
import pathlib
from typing import Callable

from afrlift._atomic import write_text_atomic
from afrlift.elevator.record import RecordError, RunRecord
from afrlift.elevator.request import MeasurementRequest

Runner = Callable[[MeasurementRequest], RunRecord]


class OutcomeStore:
    """A directory of ``<key>.npz`` run records (plus ``<key>.json`` requests, ``fills/``)."""

    def __init__(self, root, runner: Runner | None = None) -> None:
        self.root = pathlib.Path(root)
        self.runner = runner
        self.runs = 0
        """Measurements this instance has simulated (not read from disk)."""

    # ---- paths --------------------------------------------------------------------------
    def path(self, key: str) -> pathlib.Path:
        return self.root / "records" / f"{key}.npz"

    @property
    def fill_dir(self) -> pathlib.Path:
        return self.root / "fills"

    def __contains__(self, request: MeasurementRequest) -> bool:
        return self.path(request.key()).exists()

    def keys(self) -> list[str]:
        d = self.root / "records"
        return sorted(p.stem for p in d.glob("*.npz")) if d.exists() else []

    # ---- access -------------------------------------------------------------------------
    def get(self, request: MeasurementRequest) -> RunRecord | None:
        """The stored record for ``request``, or None."""
        p = self.path(request.key())
        if not p.exists():
            return None
        return RunRecord.load(p)

    def put(self, request: MeasurementRequest, record: RunRecord) -> None:
        key = request.key()
        record.save(self.path(key))
        write_text_atomic(self.root / "records" / f"{key}.json",
                          json.dumps(request.to_dict(), indent=1, sort_keys=True))

    def get_or_run(self, request: MeasurementRequest) -> RunRecord:
        """The record for ``request``: read from the store, else simulated once and stored."""
        key = request.key()
        p = self.path(key)
        if p.exists():
            try:
                return RunRecord.load(p)
            except RecordError:
                pass
        lock_dir = self.root / "locks"
        lock_dir.mkdir(parents=True, exist_ok=True)
        with open(lock_dir / f"{key}.lock", "w") as lock:
            fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
            try:
                if p.exists():
                    try:
                        return RunRecord.load(p)
                    except RecordError:
                        os.replace(p, p.with_suffix(".corrupt"))
                record = self._run(request)
                self.put(request, record)
                return record
            finally:
                fcntl.flock(lock.fileno(), fcntl.LOCK_UN)

    def _run(self, request: MeasurementRequest) -> RunRecord:
        self.runs += 1
        if self.runner is not None:
            return self.runner(request)
        from afrlift.elevator.measure import run_measurement
        return run_measurement(request, cache_dir=self.fill_dir)
