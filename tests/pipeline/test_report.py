"""The engineer's report from hand-made stage results: the summary (recommended speed, whether
each agent reached it), warnings where a figure says not to trust a part, readable headers with
units, no raw dicts or reprs, Table 4's m_o/m_i beside the article's, and the section hook."""
from __future__ import annotations

import html.parser
import re

import pytest
from omegaconf import OmegaConf

from afrlift.pipeline import report
from afrlift.pipeline.agent import AgentResult
from afrlift.pipeline.dqn import DQNStageResult, with_dqn
from afrlift.pipeline.evaluation import EvaluationResult
from afrlift.pipeline.segmenter import SegmenterResult
from afrlift.pipeline.report_summary import summary_rows
from orchestrator.build import build_plan

from conftest import ROOT, TINY, compose_cfg

WOOD_T4 = {"material": "wood", "psd": [0.21, 0.17, 0.62], "infeed_rate": 0.5}
WOOD_TR = {"material": "wood", "psd": [0.55, 0.4, 0.05], "infeed_rate": 0.5}


def _trace(name, ctx, speeds):
    return {"scenario": {"name": name, "context": ctx, "start_speed": speeds[0]}, "speeds": speeds}


def _eval_row(name, psd, final, success, failure="", cycle="", optimum=1.0, share=0.97):
    return {"scenario": name, "material": "wood", "psd": psd, "start_speed": 2.0, "final_speed": final,
            "agent_success": success, "agent_steps": 3, "agent_cycle": bool(cycle),
            "agent_cycle_states": cycle, "agent_failure": failure, "agent_outlet_share": share,
            "agent_simulations": 3, "sweep_optimum_speed": optimum, "sweep_optimum_share": 0.99,
            "sweep_simulations": 3, "sweep_lowest_success_speed": 1.0, "abs_error_speed": abs(final - optimum),
            "within_one_step": abs(final - optimum) <= 0.5, "within_one_step_of_lowest_success": True,
            "within_smallest_step": abs(final - optimum) <= 0.5, "search_speed": 1.0, "search_share": 0.99,
            "search_success": True, "search_simulations": 2}


@pytest.fixture
def results():
    seg = SegmenterResult(
        key="s", dir="/d", checkpoint="/d/best.pt", checkpoint_sha256="ab", cached=True, wall_s=1.0,
        model="unet", table3={"test": {"dice": 0.91, "precision": 0.9, "iou": 0.85},
                              "shifted": {"dice": 0.08, "precision": 0.1, "iou": 0.04}},
        best_dice=0.91, best_epoch=3, epochs_run=4, stopped_because="max_epochs", train_seconds=12.0,
        n_parameters=124385, amp={"device": "cpu", "dtype": "float32", "reason": "amp='off'"},
        train_config={"batch_size": 8, "epochs": 4, "lr": 1e-3}, dataset_root="/r")
    a3c = AgentResult(key="a", dir="/a", cached=False,
                      summary={"episodes": 6, "env_steps": 12, "optimizer_steps": 6, "distinct_states": 8,
                               "worker_deaths": 0}, masks_key="m", masks_precomputed=3,
                      train_success_last20pct=0.9, wall_s=4.0)
    rows = [_eval_row("table4_wood", "21/17/62", 1.0, True),
            _eval_row("train_00", "55/40/5", 1.5, False, "cycle", "1.00 -> 1.50 -> 1.00")]
    traces = [_trace("table4_wood", WOOD_T4, [2.0, 1.5, 1.0]),
              _trace("train_00", WOOD_TR, [2.0, 1.5, 1.0, 1.5])]
    ev = EvaluationResult(
        rows=rows, table4=[{"scenario": "table4_wood", "material": "wood", "psd": "21/17/62",
                            "initial_speed": 1.8, "final_speed": 1.0, "m_i": 0.2, "m_o": 0.19,
                            "success": True, "steps": 2}],
        metrics={"success_rate": 0.5, "within_one_step": 1.0, "within_smallest_step": 1.0,
                 "mean_outlet_share": 0.97, "sweep_success_rate": 1.0, "search_success_rate": 1.0,
                 "scenarios": 2},
        agreement={"n": 2, "mean_abs_reward_diff": 0.05, "max_abs_reward_diff": 0.1,
                   "mean_abs_share_diff": 0.02, "branch_agreement": 1.0, "share_correlation": 0.9},
        distinct_states=12, wall_s=0.5, traces=traces, sweeps=[], searches=[])
    dqn_rows = [{"scenario": "table4_wood", "material": "wood", "psd": "21/17/62", "start_speed": 2.0,
                 "final_speed": 2.0, "success": True, "steps": 1, "failure": "", "cycle_states": "",
                 "outlet_share": 0.96, "simulations": 1},
                {"scenario": "train_00", "material": "wood", "psd": "55/40/5", "start_speed": 2.0,
                 "final_speed": 1.0, "success": True, "steps": 2, "failure": "", "cycle_states": "",
                 "outlet_share": 0.98, "simulations": 3}]
    dqn = DQNStageResult(key="q", dir="/q", cached=False,
                         summary={"timesteps": 600, "episodes": 100, "successes": 90, "n_simulations": 15},
                         rows=dqn_rows, metrics={"success_rate": 1.0, "mean_outlet_share": 0.97,
                                                 "scenarios": 2, "play_simulations": 4},
                         traces=[_trace("table4_wood", WOOD_T4, [2.0]), _trace("train_00", WOOD_TR, [2.0, 1.5, 1.0])],
                         wall_s=5.0)
    return {"segmenter": seg, "a3c": a3c, "dqn": dqn, "evaluate": ev}


@pytest.fixture
def plan(tmp_path):
    return build_plan(OmegaConf.to_container(compose_cfg(["+experiment=wood", *TINY], tmp_path),
                                             resolve=True), ROOT)


class _Cells(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.headers, self._in = [], False

    def handle_starttag(self, tag, attrs):
        if tag == "th":
            self._in, self._text = True, ""

    def handle_data(self, data):
        if self._in:
            self._text += data

    def handle_endtag(self, tag):
        if tag == "th":
            self._in = False
            self.headers.append(self._text)


def _write(plan, results, tmp_path):
    timings = {"a3c": 4.0, "dqn": 5.0, "evaluate": 0.5, "total": 9.5}
    return report.write_report(plan, results, {}, timings, tmp_path).read_text()


def test_summary_gives_the_recommended_speed_and_whether_each_agent_reached_it(plan, results, tmp_path):
    rows = summary_rows(plan, results)
    assert [(r["scenario"], r["speed"], r["a3c"], r["dqn"]) for r in rows] == [
        ("table4_wood", 1.0, "yes", "no: succeeded at 2.00 m/s, 1.00 m/s from it"),
        ("train_00", 1.0, "no: cycle (1.00 -> 1.50 -> 1.00 m/s)", "yes")]
    text = _write(plan, results, tmp_path)
    summary = text[text.index("<h2>Summary</h2>"):text.index("<h2>Stages of this run</h2>")]
    assert "Recommended belt speed [m/s]" in summary and "A3C reached it" in summary and "DQN reached it" in summary
    assert "a DQN baseline (Stable-Baselines3) of" in summary


def test_warnings_name_the_untrustworthy_segmenter_and_the_agent_failure(plan, results, tmp_path):
    text = _write(plan, results, tmp_path)
    warnings = text[text.index("<h2>Warnings</h2>"):text.index("<h2>Stages of this run</h2>")]
    assert "shifted set" in warnings and "0.08" in warnings and "do not use it on real frames" in warnings
    assert "<b>A3C</b> on train_00" in warnings and "cycle (1.00 -&gt; 1.50 -&gt; 1.00 m/s)" in warnings
    assert "synthetic test set" not in warnings          # its dice 0.91 is above the threshold
    assert "DQN</b> on" not in warnings                   # it succeeded everywhere (off target once)


def test_headers_are_readable_with_units_and_no_raw_dicts_or_reprs(plan, results, tmp_path):
    text = _write(plan, results, tmp_path)
    for raw in ('{"', "{'", "DiscreteContexts(", "ElevatorContext(", "sweep_optimum_speed"):
        assert raw not in text, raw
    parser = _Cells()
    parser.feed(text)
    assert len(parser.headers) > 60
    snake = [h for h in parser.headers if re.fullmatch(r"[a-z0-9]+(_[a-z0-9]+)+", h)]
    assert not snake, snake
    for h in parser.headers:
        if "speed" in h.lower() and not h.startswith(("A3C within", "Article")):
            assert "[m/s]" in h, h
        if "share" in h.lower() and "m_o/m_i [-]" not in h:
            assert "[%]" in h or "[-]" in h, h
    assert "precision float32 on cpu (amp=&#x27;off&#x27;)" in text
    # every table scrolls inside its own box
    assert text.count("<table") == text.count("<div class='scroll'><table>")


def test_table4_shows_m_o_over_m_i_beside_the_articles(plan, results, tmp_path):
    text = _write(plan, results, tmp_path)
    t4 = text[text.index("Table 4: RL testing"):]
    t4 = t4[:t4.index("</table>")]
    assert "m_o/m_i [-]" in t4 and "Article m_o/m_i" in t4
    assert ">0.950<" in t4                          # 0.19 / 0.2
    assert ">0.955<" in t4                          # 2.7993 / 2.9301


def test_dqn_rows_sit_beside_the_agent_rows(results):
    rows = with_dqn(results["evaluate"].rows, results["dqn"])
    assert [(r["scenario"], r["final_speed"], r["dqn_final_speed"], r["dqn_simulations"]) for r in rows] == [
        ("table4_wood", 1.0, 2.0, 1), ("train_00", 1.5, 1.0, 3)]
    assert with_dqn(results["evaluate"].rows, None) == results["evaluate"].rows


def test_a_section_added_for_a_stage_follows_its_other_sections(plan, results, tmp_path, monkeypatch):
    extra = lambda plan, ev, results: f"<h2>Infeed</h2><p>{len(ev.rows)} rows</p>"  # noqa: E731
    monkeypatch.setattr(report, "SECTIONS", [*report.SECTIONS, ("evaluate", extra)])
    text = _write(plan, results, tmp_path)
    assert text.index("<h2>Evaluation</h2>") < text.index("<h2>Infeed</h2><p>2 rows</p>")
    monkeypatch.setattr(report, "SECTIONS", [*report.SECTIONS, ("not_run", extra)])
    assert _write(plan, results, tmp_path).count("<h2>Infeed</h2>") == 1


def test_rows_of_another_kind_of_evaluation_are_left_to_their_own_section(plan, results, tmp_path):
    ev = results["evaluate"]
    other = {"scenario": "infeed_00", "material": "wood", "final_speed": 1.2, "final_infeed": 0.5}
    results["evaluate"] = type(ev)(**{**ev.__dict__, "rows": [*ev.rows, other]})
    assert [r["scenario"] for r in summary_rows(plan, results)] == ["table4_wood", "train_00"]
    text = _write(plan, results, tmp_path)
    assert "infeed_00" not in text and "<h2>Evaluation</h2>" in text
