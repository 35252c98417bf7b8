"""The pipeline layer: stage order and imports, results through JSON, the fill's executor seam,
the cache helpers and the one validation helper."""
from __future__ import annotations

import ast
import dataclasses
import pathlib
import re

import numpy as np
import pytest
from omegaconf import OmegaConf

import afrlift.pipeline
from afrlift.control import ElevatorContext
from afrlift.control.known_problem import TableMeasure
from afrlift.pipeline import Cache, fill
from afrlift.pipeline.agent import AgentResult
from afrlift.pipeline.cache import build_once, link_or_copy
from afrlift.pipeline.configs import FILL_BACKENDS, DatasetConfig, FillConfig, SweepConfig
from afrlift.pipeline.dataset import DatasetResult
from afrlift.pipeline.dqn import DQNStageResult
from afrlift.pipeline.evaluation import EvaluationResult
from afrlift.pipeline.plan import request
from afrlift.pipeline.segmenter import SegmenterResult
from afrlift.pipeline.stages import NAMES, STAGES, to_run
from afrlift.pipeline.sweep import SweepResult
from afrlift.validation import InvalidValue
from orchestrator.build import build_plan

from conftest import ROOT, TINY, compose_cfg

PKG = pathlib.Path(afrlift.pipeline.__file__).parent


def plan_of(overrides, tmp_path):
    return build_plan(OmegaConf.to_container(compose_cfg(overrides, tmp_path), resolve=True), ROOT)


def test_each_stage_module_imports_only_the_stages_before_it():
    order = [s.__name__ for s in STAGES]
    for k, stage in enumerate(STAGES):
        tree = ast.parse(pathlib.Path(stage.__file__).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module in order:
                assert order.index(node.module) < k, f"{stage.__name__} imports {node.module}"


def test_stage_names_keep_the_config_spelling_and_end_with_the_report_then_the_monitor():
    assert NAMES == ("fill", "dataset", "segmenter", "a3c", "dqn", "evaluate", "sweep", "report", "monitor")


def test_a_stage_asked_for_alone_brings_what_it_reads_in_order(tmp_path):
    plan = plan_of(["+experiment=wood", *TINY, "stages=[evaluate]"], tmp_path)
    assert [s.NAME for s in to_run(plan)] == ["dataset", "segmenter", "a3c", "dqn", "evaluate"]
    truth = plan_of(["+experiment=wood", *TINY, "stages=[evaluate]", "vision.mask_source=truth"], tmp_path)
    assert [s.NAME for s in to_run(truth)] == ["a3c", "dqn", "evaluate"]
    # the DQN baseline off: the evaluation needs only the agent (and its masks' segmenter)
    off = ["evaluation.dqn_steps=0"]
    plan = plan_of(["+experiment=wood", *TINY, "stages=[evaluate]", *off], tmp_path)
    assert [s.NAME for s in to_run(plan)] == ["dataset", "segmenter", "a3c", "evaluate"]
    truth = plan_of(["+experiment=wood", *TINY, "stages=[evaluate]", "vision.mask_source=truth", *off], tmp_path)
    assert [s.NAME for s in to_run(truth)] == ["a3c", "evaluate"]
    listed = plan_of(["+experiment=wood", *TINY, "stages=[dqn]", "vision.mask_source=truth", *off], tmp_path)
    assert to_run(listed) == []
    sweep = plan_of(["+experiment=sweep", *TINY], tmp_path)
    assert [s.NAME for s in to_run(sweep)] == ["fill", "sweep"]


RESULTS = [
    fill.FillResult(states=3, cached=1, simulated=2, wall_s=1.5, record_wall_s_mean=0.7),
    DatasetResult(key="k", root="/r", records_train=2, records_test=1, frames_train=8, frames_test=4,
                  images=(16, 8, 8), cached=False, wall_s=2.0),
    SegmenterResult(key="s", dir="/d", checkpoint="/d/best.pt", checkpoint_sha256="ab", cached=True,
                    wall_s=1.0, model="unet", table3={"test": {"dice": 0.9}}, best_dice=0.9, best_epoch=1,
                    epochs_run=2, stopped_because="epochs", train_seconds=3.0, n_parameters=10,
                    amp={"enabled": False}, train_config={"lr": 0.001}, dataset_root="/r"),
    AgentResult(key="a", dir="/a", cached=False, summary={"episodes": 6}, masks_key="m",
                masks_precomputed=3, train_success_last20pct=0.5, wall_s=4.0),
    DQNStageResult(key="q", dir="/q", cached=False, summary={"timesteps": 600, "n_simulations": 3},
                   rows=[{"scenario": "train_00", "final_speed": 1.0}], metrics={"success_rate": 1.0},
                   traces=[], wall_s=2.0),
    EvaluationResult(rows=[{"scenario": "train_00"}], table4=[], metrics={"success_rate": 1.0},
                     agreement=None, distinct_states=3, wall_s=0.5, traces=[], sweeps=[], searches=[]),
    SweepResult(rows=[{"speed": 1.0}], material="wood", psd=(0.5, 0.5, 0.0), mask_source="truth",
                best_outlet_share=0.9, best_speed=1.0, wall_s=0.1),
]


@pytest.mark.parametrize("result", RESULTS, ids=lambda r: type(r).__name__)
def test_stage_result_saves_to_and_loads_from_json(result, tmp_path):
    path = tmp_path / "result.json"
    result.save(path)
    assert type(result).load(path) == result


def _table_executor(calls: list):
    """Executor measuring each request from the known outcome table (no DEM)."""
    table = TableMeasure()

    def execute(requests, store_root, workers, progress):
        for r in requests:
            calls.append(r.speed)
            ctx = ElevatorContext(r.material.name, tuple(r.psd.fractions), r.infeed.value)
            yield r, dataclasses.replace(table(ctx, r.speed), key=r.key())
    return execute


def test_fill_stores_what_its_executor_returns_and_asks_only_for_what_is_missing(tmp_path):
    plan = plan_of(["+experiment=wood", *TINY], tmp_path)
    cache = Cache(plan.cache_dir, plan.store_dir)
    reqs = tuple(request(plan, "wood", v) for v in (1.5, 1.0, 1.0, 2.0))      # one duplicate
    calls: list = []
    res = fill.run(fill.FillInputs(reqs[:2]), FillConfig(workers=3), cache, execute=_table_executor(calls))
    assert (res.states, res.cached, res.simulated) == (2, 0, 2) and calls == [1.0, 1.5]   # low speed first
    res = fill.run(fill.FillInputs(reqs), FillConfig(), cache, execute=_table_executor(calls))
    assert (res.states, res.cached, res.simulated) == (3, 2, 1) and calls == [1.0, 1.5, 2.0]
    stored = cache.store.get(reqs[0])
    assert stored.outlet_share == pytest.approx(TableMeasure()(ElevatorContext("wood", (0.5, 0.5, 0.0)), 1.5).outlet_share)
    assert set(fill.EXECUTORS) == set(FILL_BACKENDS)


def test_build_once_keeps_a_verified_directory_and_renames_a_new_build(tmp_path):
    def verify(d):
        if not (d / "done").exists():
            raise ValueError(f"{d} is not built")
        return d
    built = []

    def build(d):
        built.append(d.name)
        d.mkdir()
        (d / "done").write_text("1")
    root = tmp_path / "artifact"
    assert build_once(root, build, verify, "artifact") == root and (root / "done").exists()
    assert built[0].startswith("artifact.tmp")
    build_once(root, build, verify, "artifact")
    assert len(built) == 1 and not list(tmp_path.glob("*.tmp*"))
    link_or_copy(root / "done", tmp_path / "run" / "done")
    assert (tmp_path / "run" / "done").read_text() == "1"


def test_a_rejected_value_names_owner_key_value_and_range():
    with pytest.raises(InvalidValue) as exc:
        DatasetConfig(height=100)
    e = exc.value
    assert (e.path, e.value) == ("DatasetConfig.height", 100) and "multiple of 16" in str(e)
    assert e.under("vision.data").path == "vision.data.height"
    with pytest.raises(InvalidValue, match=r"'SweepConfig.speeds' = 9.0 .*\[0.1, 5.0\]"):
        SweepConfig(speeds=(1.0, 9.0))
    with pytest.raises(ValueError):                  # an InvalidValue is a ValueError
        FillConfig(workers=0)
    with pytest.raises(InvalidValue, match=r"'FillConfig.backend' = 'slurm'.*local"):
        FillConfig(backend="slurm")
    assert np.isnan(fill.FillResult(1, 1, 0, 0.0, float("nan")).record_wall_s_mean)


def test_the_dqn_baseline_without_stable_baselines3_is_left_out_naming_the_extra(tmp_path, monkeypatch, caplog):
    import importlib.util
    import logging

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "stable_baselines3" else real(name, *a))
    with caplog.at_level(logging.WARNING):
        plan = plan_of(["+experiment=wood", *TINY], tmp_path)
    assert plan.evaluation.dqn_steps == 0
    assert "dqn" not in afrlift.pipeline.stages.to_run(plan)
    assert re.search(r"evaluation.dqn_steps' = 600 .*pip install 'afrlift\[sb3\]'", caplog.text)
    monkeypatch.setattr(importlib.util, "find_spec", real)
    assert plan_of(["+experiment=wood", *TINY], tmp_path).evaluation.dqn_steps == 600
