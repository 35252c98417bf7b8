"""`fill.backend=ray` through the orchestrator: the fill stage sends its records to the Ray
cluster, writes them into the store itself, and the store equals a local-backend fill's;
bad backend values fail at start-up with the key named."""
from __future__ import annotations

import json
import pathlib

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

import orchestrator.schema  # noqa: F401  (registers config_schema)
from orchestrator import run
from orchestrator.build import ConfigError, build_plan

from scaleout_fixtures import assert_same_store, ray_cluster  # noqa: F401 (fixtures)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ["+experiment=sweep", "progress=false", "stages=[fill,sweep]", "scene.buckets_measured=1",
         "psd.fractions=[0.55,0.45,0.0]", "sweep.speeds=[1.0,1.5,2.0]", "dem.threads=1"]


def _cfg(overrides):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


@pytest.mark.slow   # shares the two-node cluster of test_ray_fill.py
def test_fill_backend_ray_fills_the_store_the_local_backend_fills(ray_cluster, tmp_path):
    cluster, _ = ray_cluster
    run(_cfg([*SWEEP, f"paths.cache_dir={tmp_path / 'local'}"]), out_dir=tmp_path / "out_local",
        base_dir=ROOT)
    run(_cfg([*SWEEP, f"paths.cache_dir={tmp_path / 'ray'}", "fill.backend=ray",
              f"fill.ray_address={cluster.address}"]), out_dir=tmp_path / "out_ray", base_dir=ROOT)
    m = json.loads((tmp_path / "out_ray" / "metrics.json").read_text())["stages"]["fill"]
    assert m["simulated"] == 3 and m["cached"] == 0
    assert_same_store(tmp_path / "local" / "outcomes", tmp_path / "ray" / "outcomes")


@pytest.mark.parametrize("override, key", [("fill.backend=dask", "fill.backend"),
                                           ("fill.ray_max_retries=-2", "fill.ray_max_retries")])
def test_bad_fill_backend_settings_fail_at_start_up(override, key):
    with pytest.raises(ConfigError, match=key):
        build_plan(OmegaConf.to_container(_cfg([*SWEEP, override]), resolve=True), base_dir=ROOT)
