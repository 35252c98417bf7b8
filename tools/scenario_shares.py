#!/usr/bin/env python3
"""Outlet share m_o / m_i of an experiment's evaluation scenarios at chosen speeds, through its
outcome store (what is missing is simulated and stored, as the fill would).

Made to check which speeds an agent must pass on its way down into a success band: from a
start above the band, an episode that ends at the first +2 can only get lower than
(last failing speed - largest action) if every speed it may land on fails (docs/control.md).

    .venv/bin/python tools/scenario_shares.py --experiment control \\
        --scenarios table4_wood random_06 random_09 random_19 --speeds 1.30 1.35 1.40 1.45 1.50

Extra arguments after ``--`` are Hydra overrides. Prints one markdown table; asserts nothing.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def make_plan(experiment: str, overrides: list[str]):
    from orchestrator.compose import compose_plan
    return compose_plan([f"+experiment={experiment}", *overrides], ROOT)


def share(job: tuple) -> tuple[float, bool]:
    measure, context, speed = job
    cached = measure.cached(context, speed)
    return measure(context, speed).outlet_share, cached


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="control")
    ap.add_argument("--scenarios", nargs="+", required=True, help="scenario names, e.g. table4_wood random_06")
    ap.add_argument("--speeds", nargs="+", type=float, required=True, help="belt speeds [m/s]")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    args = ap.parse_args()
    plan = make_plan(args.experiment, args.overrides)
    by_name = {s.name: s for s in plan.scenarios}
    unknown = [n for n in args.scenarios if n not in by_name]
    if unknown:
        raise SystemExit(f"--scenarios {unknown} not in experiment {args.experiment!r}; allowed: {sorted(by_name)}")
    from afrlift.pipeline.plan import measure as store_measure
    measure = store_measure(plan)
    jobs = [(measure, by_name[n].context, v) for n in args.scenarios for v in args.speeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max(1, args.workers)) as ex:
        res = list(ex.map(share, jobs))
    print(f"| scenario (start m/s) | {' | '.join(f'{v:.2f}' for v in args.speeds)} |")
    print("|---|" + "---|" * len(args.speeds))
    for k, n in enumerate(args.scenarios):
        row = res[k * len(args.speeds):(k + 1) * len(args.speeds)]
        print(f"| {n} ({by_name[n].start_speed:g}) | " + " | ".join(f"{s:.3f}" for s, _ in row) + " |")
    simulated = sum(not c for _, c in res)
    print(f"\n{len(res)} records, {simulated} simulated, {time.perf_counter() - t0:.1f} s wall")


if __name__ == "__main__":
    main()
