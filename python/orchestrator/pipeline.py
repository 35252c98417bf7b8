"""``run(cfg)``: the config into the library's typed configs once, then one loop over the stage
list (``afrlift.pipeline.stages``), then the report and ``metrics.json``."""
from __future__ import annotations

import json
import logging
import pathlib
import time

from omegaconf import DictConfig, OmegaConf

from afrlift.pipeline import Cache, Plan
from afrlift.pipeline.publish import publish
from afrlift.pipeline.report import write_report
from afrlift.pipeline.results import plain
from afrlift.pipeline.stages import MONITOR, REPORT, to_run
from orchestrator.build import ConfigError, build_plan

log = logging.getLogger("orchestrator")

SUMMARY_LEAVES_OUT = ("rows", "table4", "agreement", "traces", "sweeps", "searches")
"""Result fields too long for metrics.json (the run directory has them as files)."""


def _hydra_dirs() -> tuple[pathlib.Path | None, pathlib.Path | None]:
    try:
        from hydra.core.hydra_config import HydraConfig
        hc = HydraConfig.get()
        return pathlib.Path(hc.runtime.output_dir), pathlib.Path(hc.runtime.cwd)
    except ValueError:  # not under @hydra.main (tests compose the config themselves)
        return None, None


def run(cfg: DictConfig, out_dir: str | pathlib.Path | None = None,
        base_dir: str | pathlib.Path | None = None) -> float:
    """Run every configured stage; returns the configured metric (for multirun sweeps).

    ``out_dir`` defaults to Hydra's output directory, ``base_dir`` (where relative cache paths
    start) to the directory the command was started in."""
    hydra_out, hydra_cwd = _hydra_dirs()
    out = pathlib.Path(out_dir or hydra_out or ".").resolve()
    base = pathlib.Path(base_dir or hydra_cwd or ".").resolve()
    out.mkdir(parents=True, exist_ok=True)
    c = OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)
    (out / "config_resolved.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(c)), encoding="utf-8")
    plan = build_plan(c, base, out)
    if plan.stages == (MONITOR,):       # a camera's video alone: no other stage, no report
        from afrlift.pipeline import monitor
        cache = Cache(plan.cache_dir, plan.store_dir)
        return monitor.run(*monitor.inputs_for(plan, {}), cache).mean_reward
    return run_stages(plan, out)["metric"]


def _usable_start_method() -> None:
    """Under Hydra's joblib launcher a job runs in a loky worker whose start method is 'loky';
    spawned grandchildren (A3C workers, the fill pool) would then fail to set it. Use spawn."""
    import multiprocessing as mp
    if mp.get_start_method(allow_none=True) not in (None, "spawn", "fork", "forkserver"):
        mp.set_start_method("spawn", force=True)


def run_stages(plan: Plan, out: pathlib.Path) -> dict:
    """The stages of ``plan`` (and those they need) in order, their files and figures into
    ``out``, then the report; returns what ``metrics.json`` holds."""
    _usable_start_method()
    cache = Cache(plan.cache_dir, plan.store_dir)
    results, figures, timings = {}, {}, {}
    t_all = time.perf_counter()
    stages = to_run(plan)
    log.info("run %s: stages %s, cache %s, output %s", plan.experiment, [s.NAME for s in stages],
             plan.cache_dir, out)
    for stage in stages:
        t0 = time.perf_counter()
        log.info("stage %s ...", stage.NAME)
        inputs, config = stage.inputs_for(plan, results)
        results[stage.NAME] = stage.run(inputs, config, cache)
        figures[stage.NAME] = publish(stage.NAME, results[stage.NAME], plan, results, out)
        timings[stage.NAME] = time.perf_counter() - t0
    metrics = dict(results["evaluate"].metrics) if "evaluate" in results else {}
    if "sweep" in results:
        metrics["best_outlet_share"] = results["sweep"].best_outlet_share
    metric = metrics.get(plan.metric, float("nan"))
    timings["total"] = time.perf_counter() - t_all
    if REPORT in plan.stages:
        t0 = time.perf_counter()
        write_report(plan, results, figures, timings, out)
        timings[REPORT] = time.perf_counter() - t0
    summary = {"experiment": plan.experiment, "metric_name": plan.metric, "metric": metric,
               "metrics": metrics, "timings": timings,
               "stages": {k: {**{f: v for f, v in r.to_dict().items() if f not in SUMMARY_LEAVES_OUT},
                              "figures": figures[k]} for k, r in results.items()}}
    (out / "metrics.json").write_text(json.dumps(plain(summary), indent=1, default=str), encoding="utf-8")
    log.info("run %s done in %.1f s: %s = %s", plan.experiment, timings["total"], plan.metric, metric)
    return summary


__all__ = ["run", "run_stages", "ConfigError"]
