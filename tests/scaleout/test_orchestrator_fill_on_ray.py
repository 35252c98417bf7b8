"""`fill.backend` settings of the orchestrator: bad values fail at start-up with the key named
(the fill on the cluster through the orchestrator is in test_ray_fill.py, beside the cluster)."""
from __future__ import annotations

import pathlib

import pytest
from omegaconf import OmegaConf

import orchestrator.schema  # noqa: F401  (registers config_schema)
from orchestrator.build import ConfigError, build_plan

from scaleout_fixtures import ROOT, SWEEP, compose_sweep as _cfg


@pytest.mark.parametrize("override, key", [("fill.backend=dask", "fill.backend"),
                                           ("fill.ray_max_retries=-2", "fill.ray_max_retries")])
def test_bad_fill_backend_settings_fail_at_start_up(override, key):
    with pytest.raises(ConfigError, match=key):
        build_plan(OmegaConf.to_container(_cfg([*SWEEP, override]), resolve=True), base_dir=ROOT)
