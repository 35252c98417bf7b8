#!/usr/bin/env python3
"""Every snapshot of one of an experiment's trainings, scored twice: its validation score on the
training contexts (what the agent stage selects by) and the evaluation's goal on the held-out
random scenarios (what the stage never looks at when it selects). Shows whether the one predicts
the other.

    .venv/bin/python tools/snapshot_scores.py --experiment infeed --training 0 \\
        --out docs/figures/infeed_snapshot_scores.csv

The training must have run (``python -m orchestrator +experiment=infeed`` first): its snapshots
and ``selection.json`` are read from the cache. Extra arguments after ``--`` are Hydra
overrides. Prints one row per snapshot; asserts nothing.
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import logging
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--experiment", default="infeed")
    ap.add_argument("--training", type=int, default=0, help="which training (seed = rl.a3c.seed + this)")
    ap.add_argument("--out", type=pathlib.Path, help="CSV of the rows")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    args = ap.parse_args()
    logging.disable(logging.INFO)
    from orchestrator.compose import compose_plan
    from afrlift.pipeline import agent, evaluation, evaluation_2d
    from afrlift.pipeline.cache import Cache
    plan = compose_plan([f"+experiment={args.experiment}", "progress=false", *args.overrides], ROOT)
    if not plan.env.two_action or not plan.a3c.snapshot_every:
        raise SystemExit(f"experiment {args.experiment!r} keeps no snapshots to score "
                         "(needs rl.env.infeed_actions and rl.a3c.snapshot_every)")
    if not 0 <= args.training < plan.a3c.trainings:
        raise SystemExit(f"--training {args.training}: allowed 0 to {plan.a3c.trainings - 1} "
                         f"(rl.a3c.trainings = {plan.a3c.trainings})")
    inputs, config = agent.inputs_for(plan, {})
    a3c = dataclasses.replace(plan.a3c, seed=plan.a3c.seed + args.training)
    config = dataclasses.replace(config, a3c=a3c)
    cache = Cache(plan.cache_dir, plan.store_dir)
    run_dir = cache.dir("a3c", agent.agent_key(inputs, config, cache))
    selection = run_dir / "selection.json"
    if not selection.exists():
        raise SystemExit(f"no {selection}: run the experiment first")
    scores = json.loads(selection.read_text())["scores"]
    base = agent.AgentResult(key="", dir=str(run_dir), cached=True, summary={}, masks_key="",
                             masks_precomputed=0, train_success_last20pct=float("nan"), wall_s=0.0)
    rows = []
    print(f"training seed {a3c.seed}: {run_dir}")
    print("| episode | validation score | goal, random scenarios | cycles |\n|---|---|---|---|")
    for s in scores:
        ev_in, ev_cfg = evaluation.inputs_for(plan, {"a3c": dataclasses.replace(base, selected=str(run_dir / s["path"]))})
        m = evaluation_2d.run_2d(ev_in, ev_cfg).metrics
        rows.append({"episode": s["episode"], "validation_score": s["score"],
                     "random_goal": m["random_goal"], "random_scenarios": m["random_scenarios"],
                     "cycles": m["cycles"]})
        print(f"| {s['episode']} | {s['score']:.2f} | {m['random_goal']}/{m['random_scenarios']} | "
              f"{m['cycles']} |", flush=True)
    if args.out:
        with open(args.out, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
