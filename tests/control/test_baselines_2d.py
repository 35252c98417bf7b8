"""2-D baselines and the two-action greedy evaluation on the known speed x infeed table."""
import numpy as np
import pytest
from control_fixtures import DiscMasks, TableMeasure, TableMeasure2D, contexts

from afrlift.control import BucketElevatorEnv, ElevatorContext, EnvConfig, StateEvaluator
from afrlift.control.baselines_2d import brute_force_sweep_2d, pattern_search_2d
from afrlift.control.evaluate import Scenario
from afrlift.control.evaluate_2d import comparison_rows_2d, run_greedy_2d
from afrlift.reward import RewardConfig

WOOD = ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3))
TWO = EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), end_at_success=False,
                reward=RewardConfig(throughput_weight=1.0))
FINE = TWO.grid()                       # 0.5-2.0 m/s, 0.05 m/s: 31 speeds
COARSE = np.round(np.arange(0.5, 2.0 + 1e-9, 0.25), 6)
INFEED = TWO.infeed_grid()              # 0.25, 0.5, 0.75, 1.0 m/s
FULL_FEED = 360.0 * 1.0 * 0.05 * 0.30   # kg/s: the whole feed at 1.0 m/s (wood, full width)


def evaluator():
    return StateEvaluator(TableMeasure2D(), DiscMasks(), TWO.reward)


class ToTheFront:
    """Raise the infeed to its top, then the speed to 1.2 m/s in 0.1 m/s steps, then hold."""

    def greedy(self, obs):
        speed, infeed = 0.5 + 1.5 * float(obs[0]), float(obs[2])
        if infeed < 1.0 - 1e-6:
            return 2 * 3 + 2          # hold speed, +0.25 infeed
        if speed < 1.2 - 1e-6:
            return 3 * 3 + 1          # +0.1 m/s, hold infeed
        return 2 * 3 + 1              # hold, hold


class InfeedSwing:
    """+infeed below 0.5 m/s of infeed, -infeed above, speed held at 0.5 m/s (never feasible)."""

    def greedy(self, obs):
        return 2 * 3 + 2 if float(obs[2]) < 0.5 - 1e-6 else 2 * 3 + 0


def test_2d_sweep_finds_the_best_feasible_point_of_its_grid():
    sw = brute_force_sweep_2d(evaluator(), WOOD, FINE, INFEED)
    assert sw.outlet_share.shape == (4, 31) and sw.n_simulations == 124
    # the whole feed at the highest infeed, at v_opt(1.0) = 1.2 m/s with share 1
    assert (sw.best_speed, sw.best_infeed_rate) == pytest.approx((1.2, 1.0))
    assert sw.best_mass_flow == pytest.approx(FULL_FEED) and sw.best_share == pytest.approx(1.0)
    coarse = brute_force_sweep_2d(evaluator(), WOOD, COARSE, INFEED)
    # on the 0.25 m/s grid 1.25 m/s is the feasible speed closest to 1.2: share 1 - 0.3 * 0.05
    assert (coarse.best_speed, coarse.best_infeed_rate) == pytest.approx((1.25, 1.0))
    assert coarse.best_mass_flow == pytest.approx(0.985 * FULL_FEED) and coarse.n_simulations == 28
    # feasible exactly within 1/6 m/s of v_opt(infeed) = 0.8 + 0.4 infeed
    v_opt = 0.8 + 0.4 * INFEED[:, None]
    assert np.array_equal(sw.success, np.abs(FINE[None, :] - v_opt) <= 1 / 6 + 1e-9)


def test_pattern_search_reaches_the_front_with_fewer_simulations_than_the_sweep():
    se = pattern_search_2d(evaluator(), WOOD, FINE, INFEED, start=(0.5, 0.25))
    assert se.success and se.best_infeed_rate == pytest.approx(1.0)
    assert se.best_mass_flow >= 0.9 * FULL_FEED
    assert se.n_simulations == len(se.history) < 124
    with pytest.raises(ValueError, match="infeed_rates"):
        pattern_search_2d(evaluator(), WOOD, FINE, [])


def test_2d_baselines_need_records_with_a_mass_flow():
    ev = StateEvaluator(TableMeasure(), DiscMasks())
    with pytest.raises(ValueError, match="mass flow"):
        brute_force_sweep_2d(ev, WOOD, COARSE, INFEED)


def test_greedy_2d_settles_on_the_front_and_is_compared_with_the_sweep():
    env = BucketElevatorEnv(TableMeasure2D(), DiscMasks(), contexts(), TWO)
    tr = run_greedy_2d(ToTheFront(), env, Scenario("wood_front", WOOD, 0.5), start_infeed_rate=0.25)
    # 3 infeed steps, 7 speed steps, then one hold that revisits (1.2, 1.0): settled
    assert tr.success and not tr.cycled and tr.steps == 11
    assert (tr.final_speed, tr.infeed_rates[-1]) == pytest.approx((1.2, 1.0))
    assert tr.mass_flow[-1] == pytest.approx(FULL_FEED)
    sw = brute_force_sweep_2d(evaluator(), WOOD, COARSE, INFEED)
    se = pattern_search_2d(evaluator(), WOOD, FINE, INFEED, start=(0.5, 0.25))
    row = comparison_rows_2d([tr], [sw], [se])[0]
    assert row["agent_mass_flow"] == pytest.approx(FULL_FEED)
    assert row["sweep_best_mass_flow"] == pytest.approx(0.985 * FULL_FEED)
    assert row["agent_within_tolerance"] is True and row["agent_simulations"] == 11
    assert row["agent_fewer_simulations"] is True and row["agent_outlet_share"] == pytest.approx(1.0)
    assert row["search_success"] is True


def test_greedy_2d_names_a_cycle_between_infeed_rates():
    env = BucketElevatorEnv(TableMeasure2D(), DiscMasks(), contexts(), TWO)
    tr = run_greedy_2d(InfeedSwing(), env, Scenario("wood_swing", WOOD, 0.5), start_infeed_rate=0.25)
    assert not tr.success and tr.failure == "cycle" and tr.steps == 2
    assert tr.cycle == [(0.5, 0.25), (0.5, 0.5)]
    assert tr.cycle_text == "0.50/0.25 -> 0.50/0.50 -> 0.50/0.25"
    with pytest.raises(ValueError, match="two-action"):
        run_greedy_2d(InfeedSwing(), BucketElevatorEnv(TableMeasure(), DiscMasks(), contexts()),
                      Scenario("x", WOOD, 0.5))
