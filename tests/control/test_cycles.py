"""Cycle detection of the greedy evaluation on the known table (control_fixtures)."""
import pytest
from control_fixtures import DiscMasks, TableMeasure, contexts

from afrlift.control import ElevatorContext, EnvConfig, EnvFactory, StateEvaluator
from afrlift.control.baselines import brute_force_sweep
from afrlift.control.cycles import first_revisit
from afrlift.control.evaluate import Scenario, comparison_rows, run_greedy

WOOD = ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3))   # success band 0.85-1.15 m/s


class Swing:
    """Large increase below 0.7 m/s, large decrease above: 0.50 <-> 0.75 m/s, never the band."""

    def greedy(self, obs):
        speed = 0.5 + 1.5 * float(obs[0])
        return 4 if speed < 0.7 else 0


class Hold:
    """Always "hold" (action 2)."""

    def greedy(self, obs):
        return 2


class AlwaysDown:
    def greedy(self, obs):
        return 1


def test_first_revisit_finds_the_loop_and_its_period():
    assert first_revisit([1.0, 1.25, 1.5]) is None
    r = first_revisit([0.6, 0.5, 0.75, 0.5, 0.75])
    assert (r.start, r.period, r.states) == (1, 2, (0.5, 0.75))
    assert r.describe() == "0.5 -> 0.75 -> 0.5"
    h = first_revisit([(1.0, 0.5), (1.0, 0.5)])
    assert (h.start, h.period, h.states) == (0, 1, ((1.0, 0.5),))


def test_a_greedy_policy_that_swings_between_two_speeds_is_a_named_failure():
    env = EnvFactory(TableMeasure(), DiscMasks(), contexts())()
    tr = run_greedy(Swing(), env, Scenario("wood_swing", WOOD, 0.5))
    assert not tr.success and tr.steps == EnvConfig().max_steps
    assert tr.speeds[:4] == pytest.approx([0.5, 0.75, 0.5, 0.75])
    assert tr.cycled and tr.cycle == pytest.approx([0.5, 0.75]) and tr.cycle_start == 0
    assert tr.cycle_text == "0.50 -> 0.75 -> 0.50" and tr.failure == "cycle"
    assert tr.to_dict()["failure"] == "cycle"
    ev = StateEvaluator(TableMeasure(), DiscMasks())
    row = comparison_rows([tr], [brute_force_sweep(ev, WOOD, EnvConfig().grid())])[0]
    assert row["agent_cycle"] is True and row["agent_failure"] == "cycle"
    assert row["agent_cycle_states"] == "0.50 -> 0.75 -> 0.50" and row["agent_success"] is False


def test_holding_outside_the_band_is_a_period_one_cycle():
    env = EnvFactory(TableMeasure(), DiscMasks(), contexts())()
    tr = run_greedy(Hold(), env, Scenario("wood_hold", WOOD, 1.6))
    assert not tr.success and tr.cycle == pytest.approx([1.6]) and tr.cycle_start == 0
    assert tr.failure == "cycle"


def test_a_successful_episode_has_no_cycle():
    env = EnvFactory(TableMeasure(), DiscMasks(), contexts())()
    tr = run_greedy(AlwaysDown(), env, Scenario("wood_1.35", WOOD, 1.35))
    assert tr.success and not tr.cycled and tr.cycle_start == -1 and tr.failure == ""
    assert tr.cycle_text == "" and tr.infeed_rates == pytest.approx([0.5, 0.5, 0.5])
