"""The Gymnasium environment: registration, check_env, episode ends, exact observations."""
import gymnasium as gym
import numpy as np
import pytest
from control_fixtures import CountingMeasure, DiscMasks, TableMeasure, contexts
from gymnasium.utils.env_checker import check_env

from afrlift.control import ENV_ID, BucketElevatorEnv, ElevatorContext, EnvConfig
from afrlift.reward import SUCCESS

WOOD = ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3))


def make(**kw):
    return gym.make(ENV_ID, measure=TableMeasure(), masks=DiscMasks(), contexts=contexts(), **kw)


def test_registered_env_passes_check_env():
    env = make()
    assert isinstance(env.unwrapped, BucketElevatorEnv)
    check_env(env.unwrapped, skip_render_check=True)


def test_env_truncates_after_25_steps():
    env = make()
    env.reset(seed=1, options={"context": WOOD, "speed": 2.0})
    for t in range(1, 26):
        _, r, terminated, truncated, info = env.step(2)  # hold at 2.0 m/s: never success
        assert not terminated and info["speed"] == 2.0 and info["step"] == t
        assert truncated == (t == 25)


def test_env_terminates_at_plus_two_reward():
    env = make()
    env.reset(seed=1, options={"context": WOOD, "speed": 1.2})
    _, r, terminated, truncated, info = env.step(1)  # 1.2 - 0.1 = 1.1 m/s, in the success band
    assert (r, terminated, truncated) == (2.0, True, False)
    assert info["branch"] == SUCCESS and info["m_o"] >= 0.95 * info["m_i"]
    assert info["speed"] == pytest.approx(1.1)
    for k in ("m_i", "m_o", "share", "red_fraction", "outlet_share", "reward_terms", "record_key"):
        assert k in info


def test_exact_observation_for_a_fixed_seed():
    env = make()
    obs, info = env.reset(seed=0)
    # seed 0 draws the paper context and a start speed of 1.45 m/s from the 0.05 m/s grid
    np.testing.assert_array_equal(
        obs, np.array([(1.45 - 0.5) / 1.5, 1.0, 0.5, 0.43, 0.05, 0.52], dtype=np.float32))
    assert info["speed"] == 1.45 and info["context"]["material"] == "paper"
    obs2, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, obs2)


def test_speeds_are_clipped_and_kept_on_the_grid():
    env = make()
    env.reset(options={"context": WOOD, "speed": 1.95})
    assert env.step(4)[4]["speed"] == 2.0
    env.reset(options={"context": WOOD, "speed": 0.55})
    assert env.step(0)[4]["speed"] == 0.5
    env.reset(options={"context": WOOD, "speed": 0.5})
    speeds = [env.step(a)[4]["speed"] for a in (3, 3, 4, 3)]
    assert speeds == [0.6, 0.7, 0.95, 1.05]
    assert EnvConfig().snap(1.2749) == 1.25 and EnvConfig().grid().size == 31


def test_repeated_states_cost_no_new_measurement(tmp_path):
    log = tmp_path / "calls.txt"
    env = BucketElevatorEnv(CountingMeasure(str(log)), DiscMasks(), contexts())
    env.reset(options={"context": WOOD, "speed": 2.0})
    for a in (0, 4, 0, 4, 2):  # 1.75, 2.0, 1.75, 2.0, 2.0
        env.step(a)
    assert len(log.read_text().splitlines()) == 2


def test_bad_inputs_raise_value_errors_naming_them():
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action = 7"):
        env.unwrapped.step(7)
    with pytest.raises(ValueError, match="max_steps = 0"):
        EnvConfig(max_steps=0)
    with pytest.raises(ValueError, match="start_speeds"):
        EnvConfig(start_speeds=(3.0,))
    with pytest.raises(ValueError, match="psd"):
        ElevatorContext("wood", (0.5, 0.5, 0.5))
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"sped": 1.0})


def test_start_speeds_from_the_configured_set():
    env = BucketElevatorEnv(TableMeasure(), DiscMasks(), contexts(),
                            EnvConfig(start_speeds=(1.0, 1.8)))
    seen = {env.reset(seed=s)[1]["speed"] for s in range(20)}
    assert seen == {1.0, 1.8}
