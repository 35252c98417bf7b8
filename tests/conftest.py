"""Shared fixtures of the whole suite.

Configurations are the real ``conf/`` composed by Hydra (lightning-hydra-template style);
``TINY`` selects ``scale=test`` (conf/scale/test.yaml), the laptop scale shrunk until a whole
``+experiment=wood`` run takes about a minute. The outcome store and every cache of the
end-to-end tests live in one session-wide temporary directory, so records are simulated once
per session. Helper modules beside the tests (control_fixtures, reward_fixtures,
vision_test_helpers) are imported by name: pytest puts each test's folder on the path.
"""
from __future__ import annotations

import json
import pathlib
import shutil

import pytest
import torch

torch.set_num_threads(1)  # the test machine's cores are shared

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"

TINY = ["scale=test", "rl.contexts.psds=[]"]   # one training context: the psd group's
"""Overrides of the end-to-end tests: the test scale."""


def compose_cfg(overrides: list[str], cache_dir: pathlib.Path | None = None):
    """The real config composed with ``overrides`` (plus the cache directory)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    import orchestrator.schema  # noqa: F401  (registers config_schema)
    GlobalHydra.instance().clear()
    extra = [f"paths.cache_dir={cache_dir}"] if cache_dir is not None else []
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides) + extra)


# ---- end-to-end runs -----------------------------------------------------------------------
@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory) -> pathlib.Path:
    d = tmp_path_factory.mktemp("afrlift_cache")
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def tiny_run(cache_dir, tmp_path_factory):
    """One end-to-end +experiment=wood run at the test scale (empty cache): (out_dir, metric,
    metrics.json)."""
    from orchestrator import run
    out = tmp_path_factory.mktemp("run_wood")
    cfg = compose_cfg(["+experiment=wood", *TINY], cache_dir)
    metric = run(cfg, out_dir=out, base_dir=ROOT)
    return out, metric, json.loads((out / "metrics.json").read_text())


# ---- DEM -----------------------------------------------------------------------------------
@pytest.fixture
def wood():
    from afrlift.dem import Material
    return Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5)


@pytest.fixture
def box_sim(wood):
    from afrlift.dem import Simulation
    sim = Simulation(dt=1e-5, domain=((0, 0, 0), (0.2, 0.2, 0.4)))
    t = sim.add_material(wood)
    for k in range(3):
        n = [0.0, 0.0, 0.0]
        n[k] = 1.0
        sim.add_plane((0, 0, 0), n, t)
        if k < 2:
            sim.add_plane((0.2, 0.2, 0.2), [-c for c in n], t)
    yield sim, t
    sim.close()


# ---- vision --------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def small_bank():
    from afrlift.vision.sprite_bank import procedural_sprite_bank
    return procedural_sprite_bank(6, seed=0, photo_size=96)


@pytest.fixture()
def window():
    from afrlift.elevator.frames import WindowGeometry
    return WindowGeometry(x_min=0.0, x_max=0.8, z_min=0.0, z_max=0.5, lip_x=0.5, lip_z=0.2,
                          reward_window=(0.0, 0.8, 0.0, 0.5), fallback_region=(0.0, 0.5, 0.0, 0.2))
