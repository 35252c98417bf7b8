"""The one reader of cache files (read, or move aside, log and report missing), the directory
builder with its lock, and the lock itself."""
from __future__ import annotations

import json
import logging
import os
import time

import pytest
from procs import start_python

from afrlift._cache_files import build_dir_once, move_aside, read_json, read_or_missing


def test_unreadable_file_is_moved_aside_logged_and_reported_missing(tmp_path, caplog):
    p = tmp_path / "marker.json"
    for n in (1, 2):
        p.write_text('{"trunc')
        with caplog.at_level(logging.WARNING, logger="afrlift.cache"):
            assert read_or_missing(p, read_json, "marker") is None
        assert not p.exists()
        assert (tmp_path / f"marker.json.corrupt-{n}").read_text() == '{"trunc'
        assert str(p) in caplog.text and f"marker.json.corrupt-{n}" in caplog.text
    p.write_text('{"a": 1}')
    assert read_or_missing(p, read_json) == {"a": 1}


def test_absent_file_is_missing_without_a_warning(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="afrlift.cache"):
        assert read_or_missing(tmp_path / "none.npz", read_json) is None
    assert caplog.text == ""


def test_a_file_rebuilt_by_another_process_is_not_moved_aside(tmp_path):
    p = tmp_path / "f.json"
    p.write_text("broken")
    before = os.stat(p)
    time.sleep(0.01)
    tmp = tmp_path / "new"
    tmp.write_text('{"ok": true}')
    os.replace(tmp, p)                       # what an atomic rebuild does
    assert move_aside(p, before) is None
    assert read_json(p) == {"ok": True}


def test_a_folder_is_built_once_and_leftovers_of_killed_builds_are_removed(tmp_path):
    root = tmp_path / "train"
    stale = tmp_path / "train.tmp999999"
    (stale / "images").mkdir(parents=True)
    builds = []

    def build(tmp):
        builds.append(tmp.name)
        tmp.mkdir()
        (tmp / "index.json").write_text(json.dumps({"n": 3}))

    def verify(folder):
        return read_json(folder / "index.json")
    assert build_dir_once(root, build, verify) == root
    assert build_dir_once(root, build, verify) == root
    assert builds == [f"train.tmp{os.getpid()}"] and not stale.exists()
    (root / "index.json").write_text("{")     # damaged: moved aside and built again
    build_dir_once(root, build, verify)
    assert len(builds) == 2 and verify(root) == {"n": 3}
    assert (tmp_path / "train.corrupt-1" / "index.json").read_text() == "{"


def test_file_lock_makes_a_second_process_wait(tmp_path):
    lock, log = tmp_path / "x.lock", tmp_path / "log"
    code = ("import sys, time; from afrlift._locks import file_lock\n"
            f"with file_lock({str(lock)!r}):\n"
            f"    open({str(log)!r}, 'a').write('in\\n'); time.sleep(2.0)\n"
            f"    open({str(log)!r}, 'a').write('out\\n')\n")
    procs = [start_python(code), start_python(code)]  # without the lock: in, in, out, out
    for p in procs:
        assert p.wait(timeout=120) == 0
    assert log.read_text().split() == ["in", "out", "in", "out"]


def test_unwatched_process_ignores_the_parent_watch():
    from afrlift._parent_watch import parent_alive, task
    with task():
        assert parent_alive()


@pytest.mark.parametrize("payload", [b"", b"PK\x03\x04 truncated"])
def test_damaged_npz_is_missing(tmp_path, payload):
    import numpy as np
    p = tmp_path / "m.npz"
    p.write_bytes(payload)
    assert read_or_missing(p, lambda q: np.load(q, allow_pickle=False)["a"]) is None
    assert (tmp_path / "m.npz.corrupt-1").exists()
