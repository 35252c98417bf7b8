"""Compose the real conf/ with a tiny set of overrides (lightning-hydra-template style).

TINY keeps the article's physics, materials and geometry and shrinks counts only: one bucket
per record, a PSD of the two larger radii (the article's radii, ~10x fewer spheres), a 0.5 m/s speed grid over 1.0-2.0 m/s (three records per context), 64 x 48 images,
one epoch of a width-4 UNET, 2 A3C workers x 3 episodes. The outcome store and every cache
live in one session-wide temporary directory, so the records are simulated once per session.
"""
from __future__ import annotations

import pathlib
import shutil

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

import orchestrator.schema  # noqa: F401  (registers config_schema)

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"

TINY = [
    "progress=false",
    "scene.buckets_measured=1",
    "rl.env.speed_min=1.0", "rl.env.speed_max=2.0", "rl.env.speed_grid=0.5",
    "rl.env.actions=[-0.5,0.0,0.5]",
    "reward.speed_min=1.0", "reward.speed_max=2.0",
    "evaluation.sweep_step=0.5", "evaluation.random_sweep_step=0.5",
    "psd.fractions=[0.55,0.4,0.05]",      # few 5 mm spheres: ~5x fewer particles per record
    "evaluation.table4=false", "evaluation.training_contexts=true", "evaluation.random_scenarios=0", "evaluation.snapshots=2", "evaluation.agreement_records=2",
    "vision.data.width=32", "vision.data.height=64", "vision.data.train_images=16",
    "vision.data.test_images=8", "vision.data.shifted_images=8",
    "vision.data.sprites_per_material=12", "vision.data.shifted_sprites=6",
    "vision.train.epochs=1", "vision.model_width=4", "vision.train.amp=off",
    "vision.train.num_threads=1", "vision.samples=2",
    "rl.a3c.processes=2", "rl.a3c.episodes_per_process=3", "rl.a3c.max_steps=6",
    "rl.env.max_steps=6",
    "fill.workers=2",
    "rl.contexts.psds=[]",                # the psd group's fractions: one training context
]


def compose_cfg(overrides: list[str], cache_dir: pathlib.Path | None = None):
    """The real config composed with ``overrides`` (plus the cache directory)."""
    GlobalHydra.instance().clear()
    extra = [f"paths.cache_dir={cache_dir}"] if cache_dir is not None else []
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides) + extra)


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory) -> pathlib.Path:
    d = tmp_path_factory.mktemp("afrlift_cache")
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def tiny_run(cache_dir, tmp_path_factory):
    """One end-to-end +experiment=wood run at TINY size (empty cache): (out_dir, metrics)."""
    import json
    from orchestrator import run
    out = tmp_path_factory.mktemp("run_wood")
    cfg = compose_cfg(["+experiment=wood", *TINY], cache_dir)
    metric = run(cfg, out_dir=out, base_dir=ROOT)
    return out, metric, json.loads((out / "metrics.json").read_text())
