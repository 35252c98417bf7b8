"""OutcomeStore: run records on disk, keyed by a hash of everything that determines them.

``get_or_run(request)`` returns the stored record for the request's key or runs the
measurement once and stores it. Several processes may share one store: a per-key lock file
(``fcntl.flock``) makes the second process wait for the first and then read its record instead
of simulating again; records are written to a temporary file and renamed into place, so a
reader never sees half a record. A corrupt record is moved aside and measured again.
Drivers that simulate elsewhere (``fill.backend=ray``) write with ``put_new``, under the same
lock, keeping a record already stored: two of them filling one store leave it as consistent as
processes do. Files and folders get the permissions the umask allows, so a group sharing the
store (umask 002) can read and add to it; on a shared file system ``flock`` needs locking
support there (NFSv4 and Lustre with ``flock`` mounted provide it).
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import pathlib
from typing import Callable, Iterator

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
        with self._locked(key):
            stored = self._load_valid(p)
            if stored is not None:
                return stored
            record = self._run(request)
            self.put(request, record)
            return record

    def put_new(self, request: MeasurementRequest, record: RunRecord) -> RunRecord:
        """Store ``record`` for ``request`` unless a valid record is stored already, and return
        the stored one: the first writer wins, so a record, once readable, never changes.

        For drivers that simulate elsewhere (Ray tasks) and write here: two drivers filling
        the same store may both simulate a request, but they take the key's lock to write, and
        the second keeps the first one's record.
        """
        key = request.key()
        with self._locked(key):
            stored = self._load_valid(self.path(key))
            if stored is not None:
                return stored
            self.put(request, record)
            return record

    @contextlib.contextmanager
    def _locked(self, key: str) -> Iterator[None]:
        lock_dir = self.root / "locks"
        lock_dir.mkdir(parents=True, exist_ok=True)
        with open(lock_dir / f"{key}.lock", "w") as lock:
            fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(lock.fileno(), fcntl.LOCK_UN)

    @staticmethod
    def _load_valid(p: pathlib.Path) -> RunRecord | None:
        """The record at ``p``; None if there is none or it was corrupt (moved aside)."""
        if not p.exists():
            return None
        try:
            return RunRecord.load(p)
        except RecordError:
            os.replace(p, p.with_suffix(".corrupt"))
            return None

    def _run(self, request: MeasurementRequest) -> RunRecord:
        self.runs += 1
        if self.runner is not None:
            return self.runner(request)
        from afrlift.elevator.measure import run_measurement
        return run_measurement(request, cache_dir=self.fill_dir)
