"""Model selection among a training's snapshots, on the known speed x infeed table."""
import dataclasses

import pytest
import torch
from control_fixtures import DiscMasks, TableMeasure2D, contexts, optimum_speed_2d

from afrlift.control import BucketElevatorEnv, ElevatorContext, EnvConfig
from afrlift.control.net import ActorCritic
from afrlift.control.selection import greedy_score_2d, select_snapshot, snapshot_episode
from afrlift.reward import RewardConfig

TWO = EnvConfig(infeed_actions=(-0.25, 0.0, 0.25), end_at_success=False, speed_min=0.8,
                speed_max=1.6, speed_grid=0.1, reward=RewardConfig(throughput_weight=1.0,
                                                                   speed_min=0.8, speed_max=1.6))
CONTEXTS = [ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3), infeed_rate=0.5),
            ElevatorContext("wood", (0.6, 0.2, 0.2), infeed_rate=1.0)]


def env():
    return BucketElevatorEnv(TableMeasure2D(), DiscMasks(), contexts(), TWO)


def always(action: int) -> ActorCritic:
    """A policy whose greedy action is ``action`` in every state."""
    m = ActorCritic(n_actions=TWO.n_actions)
    with torch.no_grad():
        m.policy.weight.zero_()
        m.policy.bias.zero_()
        m.policy.bias[action] = 1.0
    return m


HOLD, MORE_FEED = 3 * 2 + 1, 3 * 2 + 2     # speed step 0 with infeed step 0 / +0.25


def expected(end_rate) -> float:
    """The score by hand: a policy that ends where it started (speed), at the infeed
    ``end_rate(context)``, meets the goal where that end is feasible (|v - v_opt| <= 1/6 m/s) and
    delivers >= 0.9 of the best feasible flow of the context's grid."""
    e = env()
    ev, speeds, rates = e.unwrapped.evaluator, TWO.grid(), TWO.infeed_grid()
    met = []
    for ctx in CONTEXTS:
        outs = [ev(dataclasses.replace(ctx, infeed_rate=float(r)), float(v)) for r in rates for v in speeds]
        best = max(o.mass_flow for o in outs if o.success)
        end = dataclasses.replace(ctx, infeed_rate=end_rate(ctx))
        for v in speeds:
            o = ev(end, float(v))
            feasible = abs(v - optimum_speed_2d(end.infeed_rate)) <= 1 / 6 + 1e-9
            assert o.success == feasible
            met.append(feasible and o.mass_flow >= 0.9 * best)
    return sum(met) / len(met)


def test_the_score_is_the_share_of_starts_that_end_at_the_goal():
    hold = greedy_score_2d(always(HOLD), env(), CONTEXTS, TWO.grid(), TWO.infeed_grid())
    more = greedy_score_2d(always(MORE_FEED), env(), CONTEXTS, TWO.grid(), TWO.infeed_grid())
    assert hold == pytest.approx(expected(lambda c: c.infeed_rate))
    assert more == pytest.approx(expected(lambda c: 1.0))
    # raising the feed to its top pays on this table (the best point is at 1.0 m/s of feed)
    assert 0.0 < hold < more


def test_the_best_snapshot_is_selected_and_a_tie_goes_to_the_later(tmp_path):
    models = {1000: always(HOLD), 2000: always(MORE_FEED), 3000: always(MORE_FEED), 4000: always(HOLD)}
    paths = []
    for ep, m in models.items():
        paths.append(tmp_path / f"episode_{ep:08d}.pt")
        torch.save(m.state_dict(), paths[-1])

    def load(p):
        m = ActorCritic(n_actions=TWO.n_actions)
        m.load_state_dict(torch.load(p, weights_only=True))
        return m

    e = env()
    best, scores = select_snapshot(paths, load, lambda m: greedy_score_2d(
        m, e, CONTEXTS, TWO.grid(), TWO.infeed_grid()))
    assert snapshot_episode(best) == 3000
    assert [s["episode"] for s in scores] == [1000, 2000, 3000, 4000]
    assert scores[0]["score"] == scores[3]["score"] < scores[1]["score"] == scores[2]["score"]


def test_bad_inputs_name_what_is_wrong(tmp_path):
    with pytest.raises(ValueError, match="at least one snapshot"):
        select_snapshot([], None, None)
    with pytest.raises(ValueError, match="episode_<n>.pt"):
        snapshot_episode(tmp_path / "model.pt")
    with pytest.raises(ValueError, match="needs contexts and speeds"):
        greedy_score_2d(always(HOLD), env(), [], TWO.grid(), TWO.infeed_grid())
