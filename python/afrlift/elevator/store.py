"""OutcomeStore: run records on disk, keyed by a hash of everything that determines them.

``get_or_run(request)`` returns the stored record for the request's key or runs the
measurement once and stores it. Several processes may share one store: a per-key lock file
(``fcntl.flock``) makes the second process wait for the first and then read its record instead
of simulating again; records are written to a temporary file and renamed into place, so a
reader never sees half a record. Each record stores the key it was made for, and a record is
served only for that key: one that is unreadable, or was copied onto another key's file, is
moved aside (``<key>.npz.corrupt-<n>``, logged) and measured again.

Drivers that simulate elsewhere (``fill.backend=ray``) write with ``put_new``, under the same
lock, keeping a record already stored: two of them filling one store leave it as consistent as
processes do. Files and folders get the permissions the umask allows, so a group sharing the
store (umask 002) can read and add to it; on a shared file system ``flock`` needs locking
support there (NFSv4 and Lustre with ``flock`` mounted provide it).

A worker process whose parent dies (:mod:`afrlift._parent_watch`) finishes the measurement in
hand and stores it before it exits.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
from typing import Callable

from afrlift._atomic import write_text_atomic
from afrlift._cache_files import read_or_missing
from afrlift._locks import file_lock
from afrlift._parent_watch import task
from afrlift.elevator.record import RunRecord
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
        """True when the store holds a readable record made for ``request``."""
        return self.get(request) is not None

    def keys(self) -> list[str]:
        d = self.root / "records"
        return sorted(p.stem for p in d.glob("*.npz")) if d.exists() else []

    # ---- access -------------------------------------------------------------------------
    def get(self, request: MeasurementRequest) -> RunRecord | None:
        """The stored record for ``request``, or None (absent, unreadable or another key's)."""
        return self._read(request.key())

    def _read(self, key: str) -> RunRecord | None:
        return read_or_missing(self.path(key), lambda p: RunRecord.load(p, key=key), "run record")

    def put(self, request: MeasurementRequest, record: RunRecord) -> RunRecord:
        """Store ``record`` under ``request``'s key (a record without a key gets it); returns
        the record as stored."""
        key = request.key()
        if record.key != key:
            if record.key:
                raise ValueError(f"OutcomeStore.put: record.key = {record.key!r} is not the "
                                 f"request's key {key!r}")
            record = dataclasses.replace(record, key=key)
        record.save(self.path(key))
        write_text_atomic(self.root / "records" / f"{key}.json",
                          json.dumps(request.to_dict(), indent=1, sort_keys=True))
        return record

    def get_or_run(self, request: MeasurementRequest) -> RunRecord:
        """The record for ``request``: read from the store, else simulated once and stored."""
        key = request.key()
        record = self._read(key)
        if record is not None:
            return record
        with file_lock(self.root / "locks" / f"{key}.lock"):
            record = self._read(key)   # another process may have stored it meanwhile
            if record is not None:
                return record
            with task():               # a worker whose parent died still stores this record
                return self.put(request, self._run(request))

    def put_new(self, request: MeasurementRequest, record: RunRecord) -> RunRecord:
        """Store ``record`` for ``request`` unless a valid record is stored already, and return
        the stored one: the first writer wins, so a record, once readable, never changes.

        For drivers that simulate elsewhere (Ray tasks) and write here: two drivers filling
        the same store may both simulate a request, but they take the key's lock to write, and
        the second keeps the first one's record."""
        key = request.key()
        with file_lock(self.root / "locks" / f"{key}.lock"):
            stored = self._read(key)
            if stored is not None:
                return stored
            return self.put(request, record)

    def _run(self, request: MeasurementRequest) -> RunRecord:
        self.runs += 1
        if self.runner is not None:
            return self.runner(request)
        from afrlift.elevator.measure import run_measurement
        return run_measurement(request, cache_dir=self.fill_dir)
