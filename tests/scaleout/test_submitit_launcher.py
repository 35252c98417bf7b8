"""The SLURM path of multiruns: `hydra/launcher=slurm` composes to submitit's SLURM launcher,
and the same launcher code runs a real sweep through submitit's local executor
(`hydra/launcher=submitit_local`: the jobs are pickled, started as processes and their results
collected the way SLURM jobs are). Skipped where hydra-submitit-launcher is not installed
(`pip install afrlift[submitit]`)."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("hydra_plugins.hydra_submitit_launcher")

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ["+experiment=sweep", "progress=false", "stages=[fill,sweep]", "scene.buckets_measured=1",
         "psd.fractions=[0.55,0.45,0.0]", "sweep.speeds=[1.0,2.0]"]


def _orchestrator(args, env, timeout):
    return subprocess.run([sys.executable, "-m", "orchestrator", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


def test_slurm_launcher_config_composes_to_submitits_slurm_launcher(tmp_path):
    proc = _orchestrator([*SWEEP, "hydra/launcher=slurm", "hydra.launcher.partition=cpu",
                          "--cfg", "hydra", "--package", "hydra.launcher"], dict(os.environ), 120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = proc.stdout
    assert "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher" in out
    assert "partition: cpu" in out and "cpus_per_task: 16" in out


@pytest.mark.slow   # two jobs as processes through submitit: ~30 s idle
def test_a_multirun_through_submitits_local_executor_runs_every_job(tmp_path):
    env = dict(os.environ, AFRLIFT_CACHE=str(tmp_path / "cache"))
    sweep_dir = tmp_path / "multi"
    proc = _orchestrator([*SWEEP, "hydra/launcher=submitit_local", "seed=0,1",
                          f"hydra.sweep.dir={sweep_dir}", "hydra.launcher.timeout_min=20", "-m"], env, 900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for job, seed in ((0, 0), (1, 1)):
        metrics = json.loads((sweep_dir / str(job) / "metrics.json").read_text())
        assert metrics["stages"]["fill"]["simulated"] == 2     # seeds differ: own records
        assert (sweep_dir / str(job) / "sweep" / "sweep.csv").read_text().count("\n") == 3
        assert "submitit_local" in (sweep_dir / str(job) / ".hydra" / "hydra.yaml").read_text() or \
               "LocalLauncher" in (sweep_dir / str(job) / ".hydra" / "hydra.yaml").read_text()
    assert list((sweep_dir / ".submitit").rglob("*_result.pkl"))      # submitit's job results
    records = list((tmp_path / "cache" / "outcomes" / "records").glob("*.npz"))
    assert len(records) == 4
