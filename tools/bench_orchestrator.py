#!/usr/bin/env python3
"""Benchmark of the orchestrator: ``+experiment=wood`` from an empty cache, then fully cached.

    python tools/bench_orchestrator.py                       # laptop scale, new temp cache
    python tools/bench_orchestrator.py --cache /tmp/afr-cache --keep -- scale=laptop fill.workers=2
    python tools/bench_orchestrator.py --cached-only --cache /tmp/afr-cache   # the 2-minute check

Prints one markdown table (wall time of each run and of each stage, records simulated, DEM
particle-steps and the throughput they imply, load average of the machine while it ran) that
can be pasted into docs/performance.md. Extra arguments after ``--`` are Hydra overrides.
The targets: <= 15 min from an empty cache, <= 2 min cached, two CPU cores.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def one_run(cache: pathlib.Path, out: pathlib.Path, overrides: list[str], experiment: str) -> dict:
    env = dict(os.environ, AFRLIFT_CACHE=str(cache))
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "orchestrator", f"+experiment={experiment}",
                           f"hydra.run.dir={out}", "progress=false", *overrides], cwd=ROOT, env=env)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"run failed with exit code {proc.returncode}; see {out}/orchestrator.log")
    m = json.loads((out / "metrics.json").read_text())
    return {"wall_s": wall, "load_start": load0, "load_end": os.getloadavg()[0], "metrics": m}


def records_stats(cache: pathlib.Path) -> dict:
    from afrlift.elevator import RunRecord
    walls, steps = [], []
    for p in glob.glob(str(cache / "outcomes" / "records" / "*.npz")):
        r = RunRecord.load(p)
        walls.append(r.wall_seconds)
        steps.append(r.particle_steps)
    return {"records": len(walls), "record_wall_s": sum(walls), "particle_steps": sum(steps),
            "max_record_wall_s": max(walls, default=0.0)}


def row(name: str, r: dict) -> str:
    t = r["metrics"]["timings"]
    st = r["metrics"]["stages"]
    stages = ", ".join(f"{k} {v:.0f}" for k, v in t.items() if k != "total")
    sim = st.get("fill", {}).get("simulated", "-")
    return (f"| {name} | {r['wall_s']:.0f} | {sim} | {stages} | {r['load_start']:.1f} -> {r['load_end']:.1f} | "
            f"{r['metrics']['metric_name']} = {r['metrics']['metric']:.3g} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cache", type=pathlib.Path, help="cache directory (default: a new temporary one)")
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--cached-only", action="store_true", help="only the cached rerun")
    ap.add_argument("--keep", action="store_true", help="keep the temporary cache")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    args = ap.parse_args(argv)
    tmp = None
    cache = args.cache
    if cache is None:
        tmp = tempfile.mkdtemp(prefix="afrlift-bench-")
        cache = pathlib.Path(tmp) / "cache"
    outs = pathlib.Path(tempfile.mkdtemp(prefix="afrlift-bench-out-"))
    lines = ["| run | wall [s] | records simulated | stages [s] | load avg | metric |",
             "|---|---|---|---|---|---|"]
    if not args.cached_only:
        r = one_run(cache, outs / "empty", args.overrides, args.experiment)
        lines.append(row("empty cache", r))
    r2 = one_run(cache, outs / "cached", args.overrides, args.experiment)
    lines.append(row("cached", r2))
    rs = records_stats(cache)
    lines.append("")
    lines.append(f"Store: {rs['records']} records, {rs['record_wall_s']:.0f} s of simulation in all "
                 f"(longest {rs['max_record_wall_s']:.0f} s), {rs['particle_steps'] / 1e6:.0f} M "
                 f"particle-steps ({rs['particle_steps'] / max(rs['record_wall_s'], 1e-9) / 1e6:.2f} M/s "
                 f"per process). Reports: {outs}/*/report.html")
    print("\n".join(lines))
    if tmp and not args.keep:
        import shutil
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
