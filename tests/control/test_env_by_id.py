"""The registered id with no wiring: a laptop elevator behind a real outcome store.

The stepping tests use a tiny state space (three speeds, 1.0-2.0 m/s, a PSD with few 5 mm
spheres, 64 x 32 masks) so that the store is filled with three real DEM records once per module.
"""
import pathlib

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

from afrlift.control import ENV_ID, BucketElevatorConfig, BucketElevatorEnv, EnvConfig, make_env
from afrlift.control.factory import MATERIAL_PRESETS, TABLE4_PSD
from afrlift.elevator import PSD, Infeed, MaterialConfig, MeasurementRequest, OutcomeStore
from afrlift.elevator import DemNumerics, SceneConfig
from afrlift.reward import RewardConfig

CONF = pathlib.Path(__file__).resolve().parents[2] / "conf"

TINY_ENV = EnvConfig(actions=(-0.5, 0.0, 0.5), speed_min=1.0, speed_max=2.0, speed_grid=0.5,
                     max_steps=6, reward=RewardConfig(speed_min=1.0, speed_max=2.0))


def tiny(cache) -> dict:
    return dict(psd=(0.55, 0.4, 0.05), cache_dir=str(cache), image_size=(64, 32),
                sprites_per_material=12, config=TINY_ENV)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("env_by_id_cache")


def _yaml(path: pathlib.Path) -> dict:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def test_material_presets_and_table4_psds_equal_the_conf_files():
    for name, preset in MATERIAL_PRESETS.items():
        assert preset == MaterialConfig(**_yaml(CONF / "material" / f"{name}.yaml"))
        assert TABLE4_PSD[name] == tuple(_yaml(CONF / "psd" / f"{name}_case.yaml")["fractions"])


def test_make_by_id_with_no_arguments_is_the_apps_laptop_wood_case(monkeypatch, tmp_path):
    monkeypatch.setenv("AFRLIFT_CACHE", str(tmp_path))
    env = gym.make(ENV_ID)
    base = env.unwrapped
    assert isinstance(base, BucketElevatorEnv)
    obs, info = env.reset(seed=3)
    # wood (0), infeed 0.5 on [0, 1], Table 4 case 1; the start speed is drawn from the grid.
    np.testing.assert_allclose(obs[1:], [0.0, 0.5, 0.21, 0.17, 0.62], atol=1e-7)
    assert obs[0] == pytest.approx((info["speed"] - 0.5) / 1.5, abs=1e-6)
    assert base.evaluator.masks.source == "truth"
    # The request is the one `python -m orchestrator +experiment=wood` (scale=laptop) makes for
    # the same state, so the environment and the app share the store's records.
    scene = SceneConfig(**{**_yaml(CONF / "scene" / "elevator.yaml"),
                           **_yaml(CONF / "scale" / "laptop.yaml")["scene"]})
    scene = SceneConfig(**{k: tuple(v) if isinstance(v, list) else v
                           for k, v in scene.__dict__.items()})
    app = MeasurementRequest(scene=scene, material=MaterialConfig(**_yaml(CONF / "material" / "wood.yaml")),
                             psd=PSD(**{k: tuple(v) if isinstance(v, list) else v
                                        for k, v in _yaml(CONF / "psd" / "wood_case.yaml").items()}),
                             infeed=Infeed(0.5, "m/s"), speed=1.25, seed=0,
                             dem=DemNumerics(threads=1))
    ours = base.evaluator.measure.request(base.context, 1.25)
    assert ours.key() == app.key()
    assert base.evaluator.measure.store_root == str(tmp_path / "outcomes")


def test_keywords_choose_material_psd_infeed_and_mask_source(tmp_path):
    env = gym.make(ENV_ID, material="paper", psd=[0.5, 0.25, 0.25], infeed=0.25,
                   cache_dir=tmp_path)
    base = env.unwrapped
    (context,) = base.contexts.contexts
    assert context.material == "paper" and context.psd == (0.5, 0.25, 0.25)
    assert context.infeed_rate == 0.25
    assert dict(base.evaluator.measure.materials)["paper"] == MATERIAL_PRESETS["paper"]
    assert base.evaluator.masks.source == "truth"
    with pytest.raises(ValueError, match="mask_source = 'segmenter' needs segmenter"):
        gym.make(ENV_ID, mask_source="segmenter", cache_dir=tmp_path)
    with pytest.raises(ValueError, match="segmenter = .* is not a file"):
        gym.make(ENV_ID, segmenter=str(tmp_path / "missing.pt"), cache_dir=tmp_path)
    with pytest.raises(ValueError, match="material = 'gravel'"):
        gym.make(ENV_ID, material="gravel")
    with pytest.raises(ValueError, match="unknown keyword"):
        gym.make(ENV_ID, colour="red")


def test_make_env_from_the_typed_config_equals_make_by_id(tmp_path):
    a = make_env(BucketElevatorConfig(material="paper", cache_dir=str(tmp_path))).unwrapped
    b = gym.make(ENV_ID, material="paper", cache_dir=tmp_path).unwrapped
    assert a.evaluator.measure == b.evaluator.measure
    assert a.contexts == b.contexts and a.config == b.config


def test_made_by_id_passes_check_env_and_steps_through_the_store(cache):
    env = gym.make(ENV_ID, **tiny(cache))
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0, options={"speed": 1.5})
    obs, reward, terminated, truncated, info = env.step(1)          # hold at 1.5 m/s
    store = OutcomeStore(str(cache / "outcomes"))
    request = env.unwrapped.evaluator.measure.request(env.unwrapped.context, 1.5)
    record = store.get(request)
    assert record is not None and info["record_key"] == request.key()
    assert info["m_i"] == pytest.approx(record.m_i) and info["m_o"] == pytest.approx(record.m_o)
    assert len(store.keys()) <= 3                                   # the tiny grid: 1.0, 1.5, 2.0
    # A second environment reads the same state from the store: the same reward, no new record.
    n = len(store.keys())
    env2 = gym.make(ENV_ID, **tiny(cache))
    env2.reset(seed=0, options={"speed": 1.5})
    assert env2.step(1)[1] == reward and len(store.keys()) == n


def test_async_vector_env_of_two_envs_made_by_id_steps(cache):
    kw = tiny(cache)
    single = gym.make(ENV_ID, **kw).unwrapped
    venv = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID, **kw)] * 2)
    try:
        obs, infos = venv.reset(seed=[0, 1])
        assert obs.shape == (2, 6)
        obs, rewards, terminated, truncated, infos = venv.step(np.array([1, 1]))   # hold
        single.reset(seed=0)
        for k in range(2):
            expected = single.outcome(float(infos["speed"][k])).reward
            assert rewards[k] == pytest.approx(expected)
    finally:
        venv.close()
