"""The Stable-Baselines3 DQN baseline on the hand-built outcome table (skipped without SB3)."""
import pytest

pytest.importorskip("stable_baselines3")

from control_fixtures import CountingMeasure, DiscMasks, TableMeasure, contexts, start_scenarios  # noqa: E402

from afrlift.control import EnvConfig, EnvFactory  # noqa: E402
from afrlift.control.baselines_sb3 import DQNConfig, load_dqn_policy, train_dqn  # noqa: E402
from afrlift.control.evaluate import evaluate  # noqa: E402


def test_dqn_counts_the_distinct_states_its_training_simulated(tmp_path):
    log = tmp_path / "calls.txt"
    fac = EnvFactory(CountingMeasure(str(log)), DiscMasks(), contexts(), EnvConfig())
    result = train_dqn(fac, DQNConfig(total_timesteps=300, learning_starts=50, seed=1))
    calls = log.read_text().splitlines()
    # One measurement per distinct state (the env caches them): the count is the simulations.
    assert result.n_simulations == len(calls) == len(set(calls))
    assert result.timesteps == 300 and result.episodes >= 300 // 25
    assert 0 <= result.successes <= result.episodes


@pytest.mark.slow
def test_dqn_learns_the_known_optimum_and_greedy_evaluation_reaches_it(tmp_path):
    # Hand-built table (a fixture, not a simulation): success band 0.85-1.15 m/s for wood and
    # 1.35-1.65 m/s for paper, worse on both sides (the bowl, as the A3C learning test).
    fac = EnvFactory(TableMeasure(above=0.8), DiscMasks(), contexts(), EnvConfig())
    result = train_dqn(fac, DQNConfig(total_timesteps=6000, seed=0))
    traces = evaluate(result.policy, fac(), start_scenarios())
    failed = [(t.scenario.name, t.speeds) for t in traces if not t.success]
    assert not failed, failed
    # The weights reload into an identical greedy policy.
    result.save_weights(tmp_path / "dqn.pt")
    again = load_dqn_policy(tmp_path / "dqn.pt", fac(), result.config)
    assert [t.speeds for t in evaluate(again, fac(), start_scenarios())] == [t.speeds for t in traces]


def test_bad_dqn_config_names_the_key():
    with pytest.raises(ValueError, match="DQNConfig.total_timesteps = 0"):
        DQNConfig(total_timesteps=0)
    with pytest.raises(ValueError, match="DQNConfig.gamma = 1.5"):
        DQNConfig(gamma=1.5)


def test_dqn_writes_tensorboard_scalars_where_a_directory_is_given(tmp_path):
    pytest.importorskip("tensorboard")
    from afrlift.scalar_log import read_scalars
    fac = EnvFactory(TableMeasure(), DiscMasks(), contexts(), EnvConfig())
    result = train_dqn(fac, DQNConfig(total_timesteps=300, learning_starts=50, seed=1),
                       tensorboard_dir=tmp_path / "tb")
    scalars = read_scalars(tmp_path / "tb" / "dqn_1")
    eps = scalars["rollout/exploration_rate"]
    assert eps and all(0.05 <= v <= 1.0 for _, v in eps) and eps[-1][0] <= result.timesteps
    assert "train/loss" in scalars
