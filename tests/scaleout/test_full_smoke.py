"""`python -m orchestrator +experiment=wood scale=full_smoke` end to end: every full-size code
path (full elevator mode over the whole bucket width, frames at scale=full's 288 x 544 pixels,
the full UNET of 31 037 633 parameters, 10 A3C processes) with tiny counts, on an empty cache."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.slow   # minutes of two cores: two full-width full-mode records, a 31 M UNET epoch
def test_full_smoke_runs_every_full_size_path_end_to_end(tmp_path):
    out = tmp_path / "out"
    env = dict(os.environ, AFRLIFT_CACHE=str(tmp_path / "cache"))
    proc = subprocess.run([sys.executable, "-m", "orchestrator", "+experiment=wood",
                           "scale=full_smoke", "progress=false", f"hydra.run.dir={out}"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    _check_outputs(out)


def _check_outputs(out: pathlib.Path) -> None:
    cfg = yaml.safe_load((out / "config_resolved.yaml").read_text())
    assert cfg["scene"]["mode"] == "full" and cfg["scene"]["slice"] is False
    assert (cfg["vision"]["data"]["width"], cfg["vision"]["data"]["height"]) == (288, 544)
    assert cfg["rl"]["a3c"]["processes"] == 10
    st = json.loads((out / "metrics.json").read_text())["stages"]
    assert set(st) >= {"fill", "dataset", "segmenter", "a3c", "evaluate"}
    # two speeds for each training context of the experiment
    assert st["fill"]["simulated"] == 2 * max(1, len(cfg["rl"]["contexts"]["psds"]))
    assert st["segmenter"]["n_parameters"] == 31_037_633 and st["segmenter"]["epochs_run"] == 1
    assert (out / "report.html").stat().st_size > 0
