"""+experiment=infeed: the plan covers speed x infeed for the training contexts and the
scenario sweeps, and at TINY size the two-action agent trains and is compared with the 2-D sweep
and pattern search end to end, comparison.csv carrying the mass flows and the report the front."""
from __future__ import annotations

import csv
import json
import math
import pathlib

from omegaconf import OmegaConf

from afrlift.control.context import psd_distance
from afrlift.pipeline import fill
from afrlift.pipeline.plan import train_states
from orchestrator import run
from orchestrator.build import build_plan

from conftest import ROOT, TINY, compose_cfg

INFEED_TINY = [*TINY, "rl.env.speed_min=1.0", "reward.speed_min=1.0", "rl.env.speed_grid=0.5",
               "rl.env.actions=[-0.5,0.0,0.5]", "rl.env.infeed_rate_grid=0.5",
               "rl.env.infeed_actions=[-0.5,0.0,0.5]",     # infeed rates 0.5 and 1.0 m/s
               "rl.contexts.materials=[wood]", "rl.contexts.psds=[[0.55,0.4,0.05]]",
               "rl.a3c.episodes_per_process=3", "rl.a3c.snapshot_every=2", "rl.a3c.trainings=2",
               "evaluation.table4=false",
               "evaluation.random_scenarios=0", "evaluation.sweep_step=0.5",
               "evaluation.random_sweep_step=0.5"]


def test_infeed_plan_fills_every_speed_x_infeed_of_training_and_sweeps(tmp_path):
    cfg = compose_cfg(["+experiment=infeed"], tmp_path)
    plan = build_plan(OmegaConf.to_container(cfg, resolve=True), ROOT)
    assert plan.env.two_action and plan.env.n_actions == 15
    assert list(plan.env.grid()) == [0.8, 1.1, 1.4, 1.7, 2.0]
    assert list(plan.env.infeed_grid()) == [0.5, 0.75, 1.0]
    names = [s.name for s in plan.scenarios]
    assert names[:2] == ["table4_wood", "table4_paper"] and len(names) == 22
    train = train_states(plan)
    # 2 materials x 16 PSDs, each at 5 speeds x 3 infeed rates
    assert len(train) == 32 * 15 == len(set((c.key, v) for c, v in train))
    assert {c.infeed_rate for c, _ in train} == {0.5, 0.75, 1.0}
    # every training PSD is held out from the evaluation: >= 0.1 from each scenario's PSD
    assert min(psd_distance(c.psd, s.context.psd) for c, _ in train for s in plan.scenarios) >= 0.1 - 1e-9
    requests = fill.inputs_for(plan, {})[0].requests
    assert len({r.key() for r in requests}) == 32 * 15 + 22 * 15 == 810


def test_infeed_experiment_end_to_end_writes_mass_flows_and_the_front(tmp_path):
    # a cache of its own: the session's is shared by tests that count what they simulate
    cfg = compose_cfg(["+experiment=infeed", *INFEED_TINY], tmp_path / "cache")
    out = tmp_path / "out"
    metric = run(cfg, out_dir=out, base_dir=ROOT)
    m = json.loads((out / "metrics.json").read_text())
    st = m["stages"]
    # 1 context x 3 speeds (1.0, 1.5, 2.0 m/s) x 2 infeed rates; the scenario is the context
    assert st["fill"]["states"] == 6 and set(st) == {"fill", "a3c", "evaluate"}
    assert st["evaluate"]["metrics"]["scenarios"] == 1 and 0.0 <= metric <= 1.0
    with open(out / "evaluation" / "comparison.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    row = rows[0]
    for k in ("agent_outlet_share", "agent_mass_flow", "sweep_best_mass_flow", "agent_simulations",
              "sweep_simulations", "search_mass_flow", "search_simulations", "agent_meets_goal"):
        assert k in row, k
    assert int(row["sweep_simulations"]) == 6 and 1 <= int(row["agent_simulations"]) <= 6
    sw = json.loads((out / "evaluation" / "sweeps_2d.json").read_text())[0]
    assert [len(r) for r in sw["mass_flow"]] == [3, 3] and sw["infeed_rates"] == [0.5, 1.0]
    # the agent's end point is a point of the sweep's grid, with the sweep's numbers there
    i = sw["infeed_rates"].index(float(row["final_infeed_rate"]))
    j = sw["speeds"].index(float(row["final_speed"]))
    assert math.isclose(float(row["agent_mass_flow"]), sw["mass_flow"][i][j], rel_tol=1e-9)
    assert math.isclose(float(row["agent_outlet_share"]), sw["outlet_share"][i][j], rel_tol=1e-9)
    # the sweep's best is the largest feasible mass flow of its grid (NaN where none is)
    feasible = [f for fr, sr in zip(sw["mass_flow"], sw["success"]) for f, s in zip(fr, sr) if s]
    best = float(row["sweep_best_mass_flow"])
    assert (math.isclose(best, max(feasible)) if feasible else math.isnan(best))
    goal = (row["agent_success"] == "True" and float(row["agent_outlet_share"]) >= 0.95
            and row["agent_within_tolerance"] == "True" and row["agent_fewer_simulations"] == "True")
    assert row["agent_meets_goal"] == str(goal)
    assert (out / "figures" / "front_wood.png").stat().st_size > 1000
    # the evaluation played the snapshot that scored best on the training context
    sel = json.loads((out / "a3c" / "selection.json").read_text())
    scores = [s["score"] for s in sel["scores"]]
    assert len(scores) >= 2 and sel["scores"][-1]["episode"] == 6
    assert max(scores) == next(s["score"] for s in sel["scores"] if s["path"] == sel["selected"])
    assert st["a3c"]["selected"] == str(pathlib.Path(st["a3c"]["dir"]) / sel["selected"])
    # two trainings (seeds 0 and 1), each in its own folder; the one played has the best snapshot
    tr = st["a3c"]["trainings"]
    assert [t["seed"] for t in tr] == [0, 1] and tr[0]["dir"] != tr[1]["dir"]
    played = next(t for t in tr if t["selected"] == st["a3c"]["selected"])
    assert played["best_score"] == max(t["best_score"] for t in tr) == max(scores)
    assert (out / "a3c" / "selected.pt").read_bytes() == pathlib.Path(st["a3c"]["selected"]).read_bytes()
    assert (out / "figures" / "a3c_selection.png").stat().st_size > 1000
    text = (out / "report.html").read_text()
    assert "belt speed and infeed rate" in text and "front_wood.png" in text
    assert "a3c_selection.png" in text and "The evaluation plays the snapshot of episode" in text
