"""The env's two-action mode (belt speed and infeed rate) on the known speed x infeed table."""
import numpy as np
import pytest
from control_fixtures import DiscMasks, TableMeasure, TableMeasure2D, contexts
from gymnasium.utils.env_checker import check_env

from afrlift.control import BucketElevatorEnv, ElevatorContext, EnvConfig
from afrlift.reward import RewardConfig

WOOD = ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3))
TWO = EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), end_at_success=False,
                reward=RewardConfig(throughput_weight=1.0))


def make(config=TWO):
    return BucketElevatorEnv(TableMeasure2D(), DiscMasks(), contexts(), config)


def test_two_action_mode_passes_check_env_and_has_15_actions():
    env = make()
    assert env.action_space.n == 15 and TWO.two_action and not EnvConfig().two_action
    check_env(env, skip_render_check=True)
    assert list(TWO.infeed_grid()) == pytest.approx([0.25, 0.5, 0.75, 1.0])
    assert [TWO.decode(a) for a in (0, 1, 2, 7, 14)] == [(-0.25, -0.25), (-0.25, 0.0), (-0.25, 0.25),
                                                        (0.0, 0.0), (0.25, 0.25)]


def test_an_action_moves_speed_and_infeed_and_the_observation_follows():
    env = make()
    obs, info = env.reset(options={"context": WOOD, "speed": 1.0, "infeed_rate": 0.5})
    assert env.context.infeed_rate == 0.5 and obs[2] == pytest.approx(0.5)
    obs, r, term, trunc, info = env.step(14)            # +0.25 m/s, +0.25 m/s of infeed
    assert env.speed == pytest.approx(1.25) and info["infeed_rate"] == pytest.approx(0.75)
    assert obs[0] == pytest.approx((1.25 - 0.5) / 1.5) and obs[2] == pytest.approx(0.75)
    # 1.25 is within 1/6 m/s of v_opt(0.75) = 1.1: feasible, paid 2 + q, not the end
    assert info["branch"] == "success" and not term and not trunc
    m_dot_full = 360.0 * 0.75 * 0.05 * 0.30
    share = 1 - 0.3 * abs(1.25 - 1.1)
    assert info["mass_flow"] == pytest.approx(share * m_dot_full)
    assert r == pytest.approx(2.0 + info["mass_flow"] / (360.0 * 1.0 * 0.05 * 0.30))
    for _ in range(3):                                  # the rate is clipped at 1.0 m/s
        env.step(8)                                     # hold speed, +0.25 infeed
    assert env.context.infeed_rate == pytest.approx(1.0)
    for _ in range(30):
        obs, r, term, trunc, info = env.step(7)         # hold, hold
        if trunc:
            break
    assert trunc and not term and env.steps == TWO.max_steps


def test_reset_draws_the_start_rate_from_the_infeed_grid():
    env = make()
    rates = {env.reset(seed=s)[1]["context"]["infeed_rate"] for s in range(40)}
    assert rates == {0.25, 0.5, 0.75, 1.0}
    one = EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), start_infeed_rates=(0.75,))
    env = make(one)
    assert {env.reset(seed=s)[1]["context"]["infeed_rate"] for s in range(10)} == {0.75}


def test_single_action_mode_is_unchanged_and_rejects_an_infeed_option():
    env = BucketElevatorEnv(TableMeasure(), DiscMasks(), contexts())
    assert env.action_space.n == 5
    env.reset(options={"context": WOOD, "speed": 1.35})
    env.step(1)
    assert env.context.infeed_rate == 0.5 and "infeed_rate" not in env._get_info()
    with pytest.raises(ValueError, match="infeed_rate"):
        env.reset(options={"context": WOOD, "infeed_rate": 0.75})


def test_bad_infeed_settings_raise_value_errors_naming_them():
    with pytest.raises(ValueError, match="infeed_actions"):
        EnvConfig(infeed_actions=(-0.25, 0.25))
    with pytest.raises(ValueError, match="infeed_rate_min"):
        EnvConfig(infeed_rate_min=1.0, infeed_rate_max=0.5)
    with pytest.raises(ValueError, match="infeed_rate_grid"):
        EnvConfig(infeed_rate_grid=0.0)
    with pytest.raises(ValueError, match="start_infeed_rates"):
        EnvConfig(start_infeed_rates=(2.0,))
    with pytest.raises(ValueError, match="end_at_success"):
        EnvConfig(end_at_success="no")
    assert np.isclose(TWO.snap_infeed(0.6), 0.5) and TWO.snap_infeed(3.0) == 1.0


def test_change_cost_is_taken_off_a_step_that_changes_the_setpoint_only():
    env = make(EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), end_at_success=False, change_cost=0.1,
                         reward=RewardConfig(throughput_weight=1.0)))
    env.reset(options={"context": WOOD, "speed": 1.0, "infeed_rate": 1.0})
    _, r_move, *_, info = env.step(10)                  # +0.1 m/s, hold infeed: 1.1 m/s
    assert r_move == pytest.approx(env.last.reward - 0.1)
    _, r_hold, *_ = env.step(7)                         # hold, hold: the same state, full pay
    assert r_hold == pytest.approx(env.last.reward) and r_hold == pytest.approx(r_move + 0.1)
    _, r_clip, *_ = env.step(8)                         # +0.25 infeed, clipped at 1.0: no change
    assert env.context.infeed_rate == 1.0 and r_clip == pytest.approx(r_hold)
    with pytest.raises(ValueError, match="change_cost"):
        EnvConfig(change_cost=-0.1)


def test_observe_outcome_appends_the_outlet_share_of_the_state_the_env_is_in():
    seen = EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), end_at_success=False, observe_outcome=True,
                     reward=RewardConfig(throughput_weight=1.0))
    env = make(seen)
    assert seen.n_obs == 7 and TWO.n_obs == 6 and env.observation_space.shape == (7,)
    check_env(env, skip_render_check=True)
    # the known table: outlet share 1 - 0.3 |v - v_opt(v_f)|, v_opt = 0.8 + 0.4 v_f
    obs, _ = env.reset(options={"context": WOOD, "speed": 2.0, "infeed_rate": 0.5})
    assert obs[6] == pytest.approx(1 - 0.3 * abs(2.0 - 1.0))       # measured at the start
    assert np.array_equal(obs[:6], make().reset(
        options={"context": WOOD, "speed": 2.0, "infeed_rate": 0.5})[0])
    obs, *_, info = env.step(1)                                     # -0.25 m/s: 1.75 m/s
    assert obs[6] == pytest.approx(1 - 0.3 * abs(1.75 - 1.0)) == pytest.approx(info["outlet_share"])
    with pytest.raises(ValueError, match="observe_outcome"):
        EnvConfig(observe_outcome="yes")
