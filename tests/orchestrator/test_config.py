"""Config composition and validation: unknown keys, wrong types and out-of-range values fail at
start-up naming the key, the value and the allowed range; every experiment composes."""
from __future__ import annotations

import os
import pickle
import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from afrlift.elevator import StoreMeasure
from afrlift.hashing import content_key
from afrlift.pipeline.plan import measure
from afrlift.vision.record_frames import RecordMasks, RenderSpec
from orchestrator.build import ConfigError, build_plan

from conftest import ROOT, TINY, compose_cfg


def plan_of(overrides, tmp_path=None):
    cfg = compose_cfg(overrides, tmp_path)
    return build_plan(OmegaConf.to_container(cfg, resolve=True), ROOT)


@pytest.mark.parametrize("experiment", ["wood", "paper", "sweep", "reward_sweep", "control"])
@pytest.mark.parametrize("scale", ["laptop", "full"])
def test_every_experiment_composes_and_builds_at_both_scales(experiment, scale, tmp_path):
    plan = plan_of([f"+experiment={experiment}", f"scale={scale}"], tmp_path)
    assert plan.experiment == experiment
    assert plan.store_dir == (tmp_path / "outcomes").resolve()


def test_laptop_is_the_default_scale_with_held_out_contexts_on_the_005_grid(tmp_path):
    from afrlift.control.context import psd_distance
    plan = plan_of(["+experiment=wood"], tmp_path)
    assert plan.scene.buckets_measured == 1 and plan.scene.slice
    assert plan.env.speed_grid == 0.05 and len(plan.env.grid()) == 31
    # five wood PSDs, none within 0.1 of Table 4's 21/17/62: every scenario is unseen
    assert [c.material for c in plan.training_contexts] == ["wood"] * 5
    assert min(psd_distance(c.psd, (0.21, 0.17, 0.62)) for c in plan.training_contexts) >= 0.1
    for s in plan.scenarios:
        assert min(psd_distance(s.context.psd, c.psd) for c in plan.training_contexts) >= 0.1, s
    assert (plan.a3c.processes, plan.a3c.episodes_per_process) == (2, 1000)
    assert [s.name for s in plan.scenarios][:1] == ["table4_wood"]
    # physics untouched by the scale: the article's radii and the material file
    assert plan.psd.radii == (0.03, 0.015, 0.005)
    assert plan.materials["wood"].density == 600.0


def test_control_experiment_holds_table4_and_its_random_scenarios_out_of_training(tmp_path):
    from afrlift.control.context import psd_distance
    plan = plan_of(["+experiment=control"], tmp_path)
    training = [c.psd for c in plan.training_contexts]
    assert {c.material for c in plan.training_contexts} == {"wood", "paper"} and len(training) == 10
    names = [s.name for s in plan.scenarios]
    assert names[:2] == ["table4_wood", "table4_paper"] and len(names) == 22
    for s in plan.scenarios:
        assert min(psd_distance(s.context.psd, p) for p in training) >= 0.1, s


def test_full_scale_has_the_articles_sizes(tmp_path):
    plan = plan_of(["+experiment=wood", "scale=full"], tmp_path)
    assert plan.scene.buckets_measured == 5 and not plan.scene.slice          # 5 buckets, full width
    d = plan.vision.data
    assert (d.train_images, d.test_images) == (3380, 820)                   # Table 1
    assert abs(d.width * d.height / (496 * 320) - 1) < 0.02      # the article's pixel count
    assert plan.train.model_kwargs == {"width": 64} and plan.train.epochs == 30 and plan.train.lr == 1e-3
    a = plan.a3c                                                               # Table 2
    assert (a.processes, a.episodes_per_process, a.max_steps, a.lr, a.gamma, a.hidden) == (10, 22, 25, 1e-3, 0.99, 32)
    assert len([s for s in plan.scenarios if s.name.startswith("random")]) == 20
    assert type(plan.contexts).__name__ == "DirichletContexts"


def test_transunet_group_uses_the_articles_learning_rate(tmp_path):
    plan = plan_of(["+experiment=paper", "vision=transunet"], tmp_path)
    assert plan.train.model == "transunet" and plan.train.lr == 1e-4
    assert plan.train.model_kwargs["widths"] == [8, 16, 32]            # laptop: a small one
    full = plan_of(["+experiment=paper", "vision=transunet", "scale=full"], tmp_path)
    assert full.train.model_kwargs == {} and full.train.epochs == 30   # article size
    assert {c.material for c in plan.training_contexts} == {"paper"}
    assert (0.43, 0.05, 0.52) not in [c.psd for c in plan.training_contexts]   # Table 4: held out
    assert [s.context.psd for s in plan.scenarios][:1] == [(0.43, 0.05, 0.52)]
    assert plan.train.crop_size is None                                # fixed input size


def test_laptop_unet_trains_on_crops_and_full_scale_on_whole_frames(tmp_path):
    plan = plan_of(["+experiment=wood"], tmp_path)
    assert plan.train.crop_size == (128, 224) and plan.train.crops_per_image == 12
    # 16 crops a step in two shares of 8, one per core
    assert (plan.train.batch_size, plan.train.data_parallel, plan.train.num_threads) == (16, 2, 2)
    with pytest.raises(ConfigError, match=r"vision.train.num_threads' = 1 .*multiple of data_parallel \(2\)"):
        plan_of(["+experiment=wood", "vision.train.num_threads=1"], tmp_path)
    laptop = {"widths": [8, 8, 16, 32], "patch_size": 2, "light_channels": ["brightness", "contrast"]}
    assert plan.train.model_kwargs == laptop   # thin deep levels
    alone = plan_of(["+experiment=wood", "vision.model_width=null"], tmp_path)
    assert alone.train.model_kwargs == laptop  # not tied to model_width
    full = plan_of(["+experiment=wood", "scale=full"], tmp_path)
    assert full.train.crop_size is None
    with pytest.raises(Exception, match=r"crop_size.*multiple of 16"):
        plan_of(["+experiment=wood", "vision.unet_patch_size=1", "vision.crop_size=[100,160]"], tmp_path)


def test_unet_patch_stem_is_a_scale_knob_and_the_image_must_fit_its_stride(tmp_path):
    hi = ["+experiment=wood"]                   # the laptop: 320 x 608 behind a stride-2 stem
    plan = plan_of(hi, tmp_path)
    assert (plan.vision.data.width, plan.vision.data.height, plan.reward.mask_pool) == (320, 608, 2)
    low = plan_of(hi + ["vision.unet_patch_size=1", "vision.data.width=160", "vision.data.height=304",
                        "vision.crop_size=[96,160]", "reward.mask_pool=1"], tmp_path)
    assert low.train.model_kwargs == {"widths": [8, 8, 16, 32], "light_channels": ["brightness", "contrast"]}
    # 304 px = 9.5 x the stride 2 * 2**4 = 32: refused before any stage, naming the key
    with pytest.raises(ConfigError, match=r"vision.data.height' = 304.*stride 32"):
        plan_of(["+experiment=wood", "vision.data.height=304"], tmp_path)
    with pytest.raises(ConfigError, match=r"vision.crop_size' = \[96, 176\].*stride 32"):
        plan_of(hi + ["vision.crop_size=[96,176]"], tmp_path)
    with pytest.raises(ConfigError, match=r"vision.unet_patch_size' = 0.*\[1, 8\]"):
        plan_of(["+experiment=wood", "vision.unet_patch_size=0"], tmp_path)


def test_unet_light_channels_are_a_scale_knob_checked_at_start_up(tmp_path):
    plain = plan_of(["+experiment=wood", "vision.unet_light_channels=[]"], tmp_path)
    assert plain.train.model_kwargs == {"widths": [8, 8, 16, 32], "patch_size": 2}   # the article's input
    both = plan_of(["+experiment=wood", "vision.unet_light_channels=[brightness,colour]"], tmp_path)
    assert both.train.model_kwargs["light_channels"] == ["brightness", "colour"]
    with pytest.raises(ConfigError, match=r"vision.unet_light_channels' = \['gain'\].*brightness"):
        plan_of(["+experiment=wood", "vision.unet_light_channels=[gain]"], tmp_path)


def test_unknown_key_fails_at_composition_naming_it():
    with pytest.raises(Exception) as exc:
        compose_cfg(["+experiment=wood", "scene.slice_widht=0.2"])
    assert "slice_widht" in str(exc.value)


def test_wrong_type_fails_at_composition_naming_key_and_value():
    with pytest.raises(Exception) as exc:
        compose_cfg(["+experiment=wood", "rl.env.speed_grid=fast"])
    assert "speed_grid" in str(exc.value) and "fast" in str(exc.value)


@pytest.mark.parametrize("override, words", [
    ("scene.slice_width=0.01", ["scene", "slice_width", "0.01", "allowed: a number in [0.125, 5.0]"]),
    ("materials.wood.restitution=1.5", ["materials.wood", "restitution", "1.5", "allowed: a number in [0.01, 1.0]"]),
    ("reward.red_threshold=1.2", ["reward", "red_threshold", "1.2", "allowed: a number in [0.0, 1.0)"]),
    ("rl.a3c.processes=0", ["rl.a3c", "processes", "0", "[1, 1024]"]),
    ("vision.train.lr=-1", ["vision.train", "lr", "-1", "(0.0, 1.0]"]),
    ("psd.fractions=[0.5,0.6,0.1]", ["psd", "fractions", "sum"]),
    ("rl.env.speed_grid=0.5", ["evaluation.sweep_step", "0.05", "multiple"]),
    ("stages=[fill,train]", ["stages", "train", "allowed"]),
    ("rl.contexts.materials=[coal]", ["rl.contexts.materials", "coal", "allowed"]),
    ("vision.data.height=100", ["vision.data.height", "100", "multiple of 16"]),
    ("vision.data.height=416", ["vision.data.width/height", "(320, 416)", "square pixels"]),
    ("vision.mask_source=camera", ["vision.mask_source", "camera", "segmenter"]),
    ("vision.unet_widths=[8,0]", ["vision.unet_widths", "[8, 0]", "channel counts"]),
    ("fill.backend=slurm", ["fill.backend", "slurm", "local"]),
    ("evaluation.agreement_records=-1", ["evaluation.agreement_records", "-1", "[1, 10000]"]),
    ("evaluation.snapshots=-1", ["evaluation.snapshots", "-1", "[1, 10000]"]),
    ("evaluation.random_seed=-1", ["evaluation.random_seed", "-1", "[0, 2**31 - 1]"]),
    ("seed=-1", ["'seed'", "-1", "[0, 2**31 - 1]"]),
    ("rl.contexts.min_distance=-1", ["rl.contexts.min_distance", "-1", "[0, 1)"]),
    ("experiment_name=../../x", ["experiment_name", "../../x", "no '..'"]),
])
def test_out_of_range_value_fails_before_any_stage_naming_key_value_and_range(override, words, tmp_path):
    with pytest.raises(ConfigError) as exc:
        plan_of(["+experiment=wood", override], tmp_path)
    msg = str(exc.value)
    for w in words:
        assert w in msg, (w, msg)


def test_library_imports_without_hydra_or_omegaconf():
    code = ("import sys, afrlift.elevator, afrlift.vision, afrlift.reward, afrlift.control;"
            "bad = [m for m in ('hydra', 'omegaconf') if m in sys.modules];"
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_measure_maps_context_to_request_and_pickles(tmp_path):
    from afrlift.control import ElevatorContext
    plan = plan_of(["+experiment=wood", *TINY], tmp_path)
    m = pickle.loads(pickle.dumps(measure(plan)))
    assert isinstance(m, StoreMeasure)
    req = m.request(ElevatorContext("paper", (0.43, 0.05, 0.52), 0.5), 1.2500000001)
    assert req.material.name == "paper" and req.material.density == 80.0
    assert req.psd.fractions == (0.43, 0.05, 0.52) and req.psd.basis == "mass"
    assert req.infeed.value == 0.5 and req.infeed.unit == "m/s" and req.speed == 1.25
    assert req.scene == plan.scene and req.dem == plan.dem
    assert not m.cached(ElevatorContext("wood", (0.21, 0.17, 0.62)), 1.0)


def test_masks_adapter_pickles_without_its_lazy_state(tmp_path):
    spec = RenderSpec(64, 40, 4, 0, str(tmp_path))
    masks = RecordMasks("truth", spec, str(tmp_path))
    masks._renderer = object()          # unpicklable-ish state is dropped
    again = pickle.loads(pickle.dumps(masks))
    assert again._renderer is None and again.key == masks.key
    with pytest.raises(ValueError, match="checkpoint"):
        RecordMasks("segmenter", spec, str(tmp_path))


def test_content_key_is_stable_and_order_free():
    assert content_key({"a": 1, "b": [1, 2]}) == content_key({"b": [1, 2], "a": 1})
    assert content_key({"a": 1}) != content_key({"a": 2})


def test_a_name_that_would_leave_outputs_is_refused_before_any_folder_is_made(tmp_path):
    """hydra.run.dir resolves experiment_name through the checking resolver, so the app stops
    before Hydra makes outputs/../../x (nothing is written outside the working directory)."""
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    proc = subprocess.run([sys.executable, "-m", "orchestrator", "+experiment=wood",
                           "experiment_name=../../escaped"], cwd=work, capture_output=True,
                          text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "python")},
                          timeout=300)
    assert proc.returncode != 0
    assert "experiment_name = '../../escaped' is not allowed" in proc.stderr + proc.stdout
    assert not (tmp_path / "escaped").exists() and not (work / "outputs").exists()


def test_tensorboard_switch_reaches_the_training_config_and_leaves_the_segmenter_key(tmp_path):
    from afrlift.pipeline.segmenter import keyed_train_config
    plain = plan_of(["+experiment=wood"], tmp_path)
    logged = plan_of(["+experiment=wood", "vision.train.tensorboard=true"], tmp_path)
    assert plain.train.tensorboard is False and logged.train.tensorboard is True
    assert keyed_train_config(plain.train) == keyed_train_config(logged.train)   # the same cached network
