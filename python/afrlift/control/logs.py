"""Training logs as CSV (one row per step, one per episode) and a JSON run header.

Column sets are fixed, so files appended across a resume stay one table.
"""
from __future__ import annotations

import csv
import json
import os
import pathlib

from afrlift._atomic import write_text_atomic

STEP_COLUMNS = ("global_step", "rank", "episode", "global_episode", "t", "action", "speed",
                "reward", "branch", "m_i", "m_o", "share", "red_fraction", "update",
                "loss_policy", "loss_value", "loss_total", "entropy")
EPISODE_COLUMNS = ("global_episode", "rank", "episode", "steps", "return", "success",
                   "start_speed", "final_speed", "material", "psd", "loss_policy", "loss_value",
                   "loss_total", "updates", "wall_s")


class CsvLog:
    """Appends dict rows with fixed columns to a CSV file (header written once)."""

    def __init__(self, path: str | os.PathLike, columns: tuple[str, ...]) -> None:
        self.path = pathlib.Path(path)
        self.columns = columns
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._fh = open(self.path, "a", newline="", encoding="utf-8")
        self._w = csv.DictWriter(self._fh, fieldnames=list(columns), extrasaction="ignore")
        if new:
            self._w.writeheader()

    def write(self, row: dict) -> None:
        self._w.writerow({k: row.get(k, "") for k in self.columns})

    def flush(self) -> None:
        self._fh.flush()

    def sync(self) -> int:
        """Flush the rows to disk (fsync) and return the file's length in bytes."""
        self._fh.flush()
        os.fsync(self._fh.fileno())
        return os.fstat(self._fh.fileno()).st_size

    def close(self) -> None:
        self._fh.close()


def read_csv(path: str | os.PathLike) -> list[dict]:
    """Rows of a log CSV as dicts of strings."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def write_json(path: str | os.PathLike, obj) -> None:
    """Atomic, indented JSON."""
    write_text_atomic(path, json.dumps(obj, indent=2, sort_keys=False, default=str))
