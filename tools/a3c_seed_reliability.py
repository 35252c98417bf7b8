"""Benchmark: how often A3C across processes learns the known problem of the control tests.

Hogwild workers interleave their updates differently on every run, so a multi-process run is not
reproducible and its success is a rate, not a yes/no: this script trains one agent per seed on
the hand-built outcome table of ``afrlift.control.known_problem`` (success band 0.85-1.15 m/s
for wood, 1.35-1.65 m/s for paper, a bowl of penalties either side), evaluates it greedily from
six start speeds per material, and prints per seed the failed scenarios, then the share of seeds
whose agent reached the band from every start.

    PYTHONPATH=python python tools/a3c_seed_reliability.py --seeds 20 --episodes 1000 \
        [--processes 2] [--set max_grad_norm=1.0 --set value_coef=0.25]
"""
from __future__ import annotations

import argparse
import pathlib
import tempfile
import time

from afrlift.control import EnvFactory
from afrlift.control.a3c import A3CConfig, A3CTrainer
from afrlift.control.evaluate import evaluate
from afrlift.control.known_problem import DiscMasks, TableMeasure, contexts, start_scenarios


def parse_overrides(items: list[str]) -> dict:
    out = {}
    for item in items:
        key, _, value = item.partition("=")
        if not key or not value:
            raise SystemExit(f"--set {item!r}: expected key=value, e.g. max_grad_norm=1.0")
        out[key] = int(value) if value.lstrip("-").isdigit() else float(value)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=1000, help="episodes per process")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="A3CConfig field to override (repeatable)")
    args = ap.parse_args()
    overrides = parse_overrides(args.set)
    fac = EnvFactory(TableMeasure(above=0.8), DiscMasks(), contexts())
    scenarios = start_scenarios()
    ok = 0
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        t0 = time.perf_counter()
        cfg = A3CConfig(processes=args.processes, episodes_per_process=args.episodes, seed=seed,
                        checkpoint_every=50, log_every_step=False, **overrides)
        with tempfile.TemporaryDirectory() as tmp:
            trainer = A3CTrainer(cfg, fac, pathlib.Path(tmp) / "run")
            trainer.train(resume=False)
        traces = evaluate(trainer.model, fac(), scenarios)
        failed = [f"{t.scenario.name}->{t.final_speed:.2f}" for t in traces if not t.success]
        ok += not failed
        print(f"seed {seed:3d}  {time.perf_counter() - t0:5.1f} s  failed {len(failed):2d}/"
              f"{len(scenarios)}  {' '.join(failed)}", flush=True)
    print(f"agents reaching the band from every start: {ok}/{args.seeds} "
          f"(processes={args.processes}, episodes/process={args.episodes}, {overrides or 'defaults'})")


if __name__ == "__main__":
    main()
