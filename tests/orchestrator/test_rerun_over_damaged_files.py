"""A rerun over damaged and swapped cache files of every stage finishes: each damaged file is
moved aside (``<name>.corrupt-1``) and rebuilt; a record copied onto another key is detected by
the fill and measured again; leftovers of a killed dataset build are removed; two runs racing
on a cold segmenter cache train it once; after a ``kill -9`` of a run during the fill its
workers store the records they were simulating and end, and the rerun simulates nothing."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from afrlift.elevator import RunRecord
from orchestrator import run

from conftest import ROOT, TINY, compose_cfg

sys.path.insert(0, str(ROOT / "tests" / "reliability"))
from procs import kill_hard, running, wait_for  # noqa: E402


def _wood_records(cache) -> list:
    """(speed, path) of the TINY wood run's three records (other tests add records of their own)."""
    wood = sorted((r.speed, p) for p in (cache / "outcomes" / "records").glob("*.npz")
                  for r in [RunRecord.load(p)] if r.speed in (1.0, 1.5, 2.0)
                  and r.config["material"]["name"] == "wood"
                  and r.config["psd"]["fractions"] == [0.55, 0.4, 0.05])
    assert [v for v, _ in wood] == [1.0, 1.5, 2.0]
    return wood


def _truncate(path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.mark.slow   # one record simulated again, A3C trained again
def test_rerun_over_damaged_and_swapped_cache_files_rebuilds_them_and_finishes(tiny_run, cache_dir, tmp_path):
    # best.pt is left intact here: a retrained one has another hash, hence other mask and A3C
    # keys, and the damaged A3C files would not be read (tests/reliability covers best.pt)
    cache = tmp_path / "cache"
    shutil.copytree(cache_dir, cache)
    keys = {name: tiny_run[2]["stages"][name]["key"] for name in ("dataset", "segmenter", "a3c")}
    wood = _wood_records(cache)
    (_, slow), (fast_speed, fast) = wood[0], wood[-1]
    shutil.copyfile(slow, fast)                               # a record copied over another key
    for p in (cache / "outcomes" / "fills").glob("*.npz"):
        _truncate(p)
    for p in (cache / "masks").rglob("*.npz"):
        _truncate(p)
    seg = cache / "vision" / "segmenter" / keys["segmenter"]
    _truncate(seg / "final.json")
    a3c = cache / "a3c" / keys["a3c"]
    _truncate(a3c / "checkpoint.pt")
    _truncate(a3c / "model.pt")
    ds = cache / "vision" / "datasets" / keys["dataset"]
    shutil.rmtree(ds / "train")
    (ds / "train.tmp999999" / "images").mkdir(parents=True)   # a killed build's leftover
    _truncate(next((ds / "test" / "images").glob("*.png")))

    cfg = compose_cfg(["+experiment=wood", *TINY], cache)
    run(cfg, out_dir=tmp_path / "out", base_dir=ROOT)
    st = json.loads((tmp_path / "out" / "metrics.json").read_text())["stages"]
    assert st["fill"]["simulated"] == 1                        # the swapped record, detected
    rec = RunRecord.load(fast)
    assert rec.speed == fast_speed and rec.key == fast.stem
    assert not st["segmenter"]["cached"] and not st["a3c"]["cached"]
    assert st["segmenter"]["key"] == keys["segmenter"] and st["a3c"]["key"] == keys["a3c"]
    for damaged in (fast, seg / "final.json", a3c / "checkpoint.pt", a3c / "model.pt", ds / "test"):
        assert damaged.with_name(damaged.name + ".corrupt-1").exists(), damaged
    assert list((cache / "outcomes" / "fills").glob("*.corrupt-1"))
    assert list((cache / "masks").rglob("*.corrupt-1"))
    assert (ds / "train" / "manifest.json").exists() and not (ds / "train.tmp999999").exists()
    eps = [ln for ln in (a3c / "episodes.csv").read_text().splitlines()[1:] if ln]
    assert len(eps) == sum(st["a3c"]["summary"]["episodes_done"])


@pytest.mark.slow   # two orchestrator processes
def test_two_runs_on_a_cold_segmenter_cache_train_it_once(tiny_run, cache_dir, tmp_path):
    cache = tmp_path / "cache"
    shutil.copytree(cache_dir, cache, ignore=shutil.ignore_patterns("segmenter"))
    env = dict(os.environ, AFRLIFT_CACHE=str(cache))
    procs = [subprocess.Popen([sys.executable, "-m", "orchestrator", "+experiment=wood", *TINY,
                               "stages=[fill,dataset,segmenter]", f"hydra.run.dir={tmp_path / str(k)}"],
                              cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True) for k in range(2)]
    for p in procs:
        assert p.wait(timeout=600) == 0, p.stderr.read()[-3000:]
    cached = sorted(json.loads((tmp_path / str(k) / "metrics.json").read_text())["stages"]["segmenter"]["cached"]
                    for k in range(2))
    assert cached == [False, True]


@pytest.mark.slow   # two records simulated by the DEM
def test_fill_killed_mid_record_leaves_no_process_and_its_records_stored(tiny_run, cache_dir, tmp_path):
    cache = tmp_path / "cache"
    shutil.copytree(cache_dir, cache, ignore=shutil.ignore_patterns("locks"))
    records = cache / "outcomes" / "records"
    gone = {p.stem for _, p in _wood_records(cache)[:2]}   # the two slowest of the three
    for key in gone:
        (records / f"{key}.npz").unlink()
    env = dict(os.environ, AFRLIFT_CACHE=str(cache))
    proc = subprocess.Popen([sys.executable, "-m", "orchestrator", "+experiment=wood", *TINY,
                             "stages=[fill,dataset]", f"hydra.run.dir={tmp_path / 'killed'}"],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    locks = cache / "outcomes" / "locks"
    # a worker creates a key's lock file when it starts simulating that key (the fill only
    # measures what a later stage needs: here the dataset)
    wait_for(lambda: locks.exists() and len(list(locks.glob("*.lock"))) == 2, 300,
             what="both fill workers to start a record")
    left = kill_hard(proc)
    assert len(left) >= 2
    wait_for(lambda: not any(running(p) for p in left), 600, interval=0.5,
             what="the killed run's workers to store their records and end")
    assert {p.stem for p in records.glob("*.npz")} >= gone   # the records in hand were stored
    for key in gone:
        assert RunRecord.load(records / f"{key}.npz", key=key).key == key
    cfg = compose_cfg(["+experiment=wood", *TINY, "stages=[fill,dataset]"], cache)
    run(cfg, out_dir=tmp_path / "rerun", base_dir=ROOT)
    st = json.loads((tmp_path / "rerun" / "metrics.json").read_text())["stages"]
    assert st["fill"]["simulated"] == 0 and st["fill"]["states"] == 3
