"""Multiruns on Ray: `hydra/launcher=ray_cluster` runs each sweep job as a Ray task (Hydra's
Ray launcher, here starting Ray on this machine on the loopback address). Skipped where
hydra-ray-launcher is not installed."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("hydra_plugins.hydra_ray_launcher")

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ["+experiment=sweep", "progress=false", "stages=[fill,sweep]", "scene.buckets_measured=1",
         "psd.fractions=[0.55,0.45,0.0]", "sweep.speeds=[1.0,2.0]"]


@pytest.mark.slow   # Ray starts, then two jobs: ~40 s idle
def test_a_multirun_on_the_ray_launcher_runs_every_job_as_a_ray_task(tmp_path):
    env = dict(os.environ, AFRLIFT_CACHE=str(tmp_path / "cache"),
               RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0")     # Ray on 127.0.0.1 only
    sweep_dir = tmp_path / "multi"
    proc = subprocess.run([sys.executable, "-m", "orchestrator", *SWEEP,
                           "hydra/launcher=ray_cluster", "hydra.launcher.ray.remote.num_cpus=1",
                           "+hydra.launcher.ray.init.num_cpus=2", "seed=0,1",
                           f"hydra.sweep.dir={sweep_dir}", "-m"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Ray Launcher is launching 2 jobs" in proc.stdout + proc.stderr
    for job in (0, 1):
        metrics = json.loads((sweep_dir / str(job) / "metrics.json").read_text())
        assert metrics["stages"]["fill"]["simulated"] == 2
        assert (sweep_dir / str(job) / "sweep" / "sweep.csv").read_text().count("\n") == 3
    assert len(list((tmp_path / "cache" / "outcomes" / "records").glob("*.npz"))) == 4
