"""+experiment=infeed at TINY size: the fill covers speed x infeed, the two-action agent trains
and is compared with the 2-D sweep and pattern search, comparison.csv carries the mass flows,
and the report draws the front."""
from __future__ import annotations

import csv
import json

from orchestrator import run

from conftest import ROOT, TINY, compose_cfg

INFEED_TINY = [*TINY, "rl.env.speed_grid=0.5", "rl.env.actions=[-0.5,0.0,0.5]",
               "rl.env.infeed_rate_grid=0.75",          # infeed rates 0.25 and 1.0 m/s
               "rl.contexts.materials=[wood]", "rl.contexts.psds=[[0.55,0.4,0.05]]",
               "evaluation.table4=false", "evaluation.random_sweep_step=0.5"]


def test_infeed_experiment_fills_speed_x_infeed_and_reports_mass_flows(cache_dir, tmp_path):
    cfg = compose_cfg(["+experiment=infeed", *INFEED_TINY], cache_dir)
    metric = run(cfg, out_dir=tmp_path, base_dir=ROOT)
    m = json.loads((tmp_path / "metrics.json").read_text())
    st = m["stages"]
    # 1 context x 2 infeed rates x 3 speeds (1.0, 1.5, 2.0 m/s); the scenario is the context
    assert st["fill"]["states"] == 6
    assert st["evaluate"]["metrics"]["scenarios"] == 1 and 0.0 <= metric <= 1.0
    with open(tmp_path / "evaluation" / "comparison.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    row = rows[0]
    for k in ("agent_outlet_share", "agent_mass_flow", "sweep_best_mass_flow", "agent_cycle",
              "search_mass_flow", "sweep_simulations"):
        assert k in row, k
    assert int(row["sweep_simulations"]) == 6 and float(row["agent_mass_flow"]) >= 0.0
    sweeps = json.loads((tmp_path / "evaluation" / "sweeps_2d.json").read_text())
    assert [len(r) for r in sweeps[0]["mass_flow"]] == [3, 3] and sweeps[0]["infeed_rates"] == [0.25, 1.0]
    assert (tmp_path / "figures" / "front_wood.png").stat().st_size > 1000
    text = (tmp_path / "report.html").read_text()
    assert "belt speed and infeed rate" in text and "front_wood.png" in text
