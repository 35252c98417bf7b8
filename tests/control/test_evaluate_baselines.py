"""Greedy evaluation, scenarios, baselines, comparison rows and plots on the known table."""
import numpy as np
import pytest
from control_fixtures import DiscMasks, TableMeasure, contexts

from afrlift.control import ElevatorContext, EnvConfig, EnvFactory, StateEvaluator
from afrlift.control.baselines import brute_force_sweep, golden_section_search
from afrlift.control.evaluate import (Scenario, comparison_rows, random_scenarios, run_greedy,
                                      table4_scenarios)
from afrlift.control.logs import EPISODE_COLUMNS, STEP_COLUMNS, CsvLog
from afrlift.control.plots import (fig20_reward, fig21_22_losses, fig23_trace, fig24_snapshots,
                                   running_mean, table4_rows, write_table)
from afrlift.reward import regions_for_mask

WOOD = ElevatorContext("wood", (1 / 3, 1 / 3, 1 / 3))
GRID = EnvConfig().grid()


class AlwaysDown:
    """A fixed policy: always the small decrease (action 1)."""

    def greedy(self, obs):
        return 1


def test_table4_scenarios_are_the_articles():
    wood, paper = table4_scenarios()
    assert (wood.context.material, wood.context.psd, wood.start_speed) == ("wood", (0.21, 0.17, 0.62), 1.8)
    assert (paper.context.material, paper.context.psd, paper.start_speed) == ("paper", (0.43, 0.05, 0.52), 1.0)


def test_random_scenarios_are_seeded_and_hold_out_training_psds():
    train = [c.psd for c in contexts().contexts]
    a = random_scenarios(20, seed=3, exclude_psds=train)
    assert [s.to_dict() for s in a] == [s.to_dict() for s in random_scenarios(20, seed=3, exclude_psds=train)]
    for s in a:
        assert sum(s.context.psd) == pytest.approx(1.0)
        assert all(np.max(np.abs(np.subtract(s.context.psd, p))) >= 0.05 for p in train)
        assert 0.5 <= s.start_speed <= 2.0
    assert len({s.context.psd for s in a}) == 20


def test_brute_force_sweep_finds_the_highest_outlet_share_and_the_lowest_successful_speed():
    ev = StateEvaluator(TableMeasure(), DiscMasks())
    sw = brute_force_sweep(ev, WOOD, GRID)
    # known table: outlet share 1 - 0.3 |v - 1.0|, peak at 1.0 m/s, >= 0.95 from 0.85 m/s
    # (0.833 off-grid) to 1.15 m/s
    assert sw.optimum_speed == pytest.approx(1.0) and sw.optimum_share == pytest.approx(1.0)
    assert sw.n_simulations == 31 and sw.success.sum() == 7
    assert sw.lowest_success_speed == pytest.approx(0.85)


def test_golden_section_search_reaches_the_band_with_fewer_simulations():
    ev = StateEvaluator(TableMeasure(), DiscMasks())
    se = golden_section_search(ev, WOOD, GRID)
    assert se.success and 0.85 - 1e-9 <= se.best_speed <= 1.15 + 1e-9
    assert se.n_simulations < 31 and len(se.history) == se.n_simulations
    full = golden_section_search(ev, WOOD, GRID, stop_at_success=False)
    assert full.best_speed == pytest.approx(0.85)  # lowest successful speed seen
    with pytest.raises(ValueError, match="objective"):
        golden_section_search(ev, WOOD, GRID, objective="mass")


def test_greedy_trace_and_comparison_with_the_sweep(tmp_path):
    env = EnvFactory(TableMeasure(), DiscMasks(), contexts())()
    tr = run_greedy(AlwaysDown(), env, Scenario("wood_1.35", WOOD, 1.35))
    assert tr.speeds == pytest.approx([1.35, 1.25, 1.15]) and tr.success and tr.steps == 2
    assert np.isnan(tr.reward[0]) and tr.reward[-1] == 2.0
    ev = StateEvaluator(TableMeasure(), DiscMasks())
    sw = brute_force_sweep(ev, WOOD, GRID)
    row = comparison_rows([tr], [sw], [golden_section_search(ev, WOOD, GRID)])[0]
    assert row["final_speed"] == pytest.approx(1.15) and row["sweep_optimum_speed"] == pytest.approx(1.0)
    assert row["within_one_step"] is True and row["agent_simulations"] == 3   # 0.15 <= 0.25
    assert row["sweep_lowest_success_speed"] == pytest.approx(0.85)
    assert row["within_one_step_of_lowest_success"] is False                 # 0.30 > 0.25
    near = comparison_rows([tr], [sw], agent_step=0.3, smallest_step=0.1)[0]
    assert near["within_one_step_of_lowest_success"] is True and near["within_smallest_step"] is False
    # plots and Table 4 files
    paths = [fig23_trace(tr, tmp_path / "fig23.png")]
    paths += write_table(table4_rows([tr]), tmp_path / "t4.csv", tmp_path / "t4.html", caption="Table 4")
    rec = TableMeasure()(WOOD, 1.35)
    masks = DiscMasks()(rec)
    regions = regions_for_mask(rec.window, masks[0].shape)
    paths.append(fig24_snapshots([masks[0]], regions, [1.35], tmp_path / "fig24.png", masks=masks))
    for p in paths:
        assert p.exists() and p.stat().st_size > 100
    assert "<table" in (tmp_path / "t4.html").read_text()


def test_training_figures_from_logs(tmp_path):
    steps, eps = CsvLog(tmp_path / "steps.csv", STEP_COLUMNS), CsvLog(tmp_path / "episodes.csv", EPISODE_COLUMNS)
    rng = np.random.default_rng(0)
    for k in range(30):
        steps.write({"global_step": k + 1, "reward": float(rng.normal())})
        eps.write({"global_episode": k + 1, "loss_total": 1.0 / (k + 1), "loss_policy": 0.1,
                   "loss_value": 0.5})
    steps.close()
    eps.close()
    out = [fig20_reward(tmp_path / "steps.csv", tmp_path / "fig20.png")]
    out += fig21_22_losses(tmp_path / "episodes.csv", tmp_path / "fig21.png", tmp_path / "fig22.png")
    assert all(p.stat().st_size > 100 for p in out)
    np.testing.assert_allclose(running_mean(np.arange(4.0), 2), [0.0, 0.5, 1.5, 2.5])
