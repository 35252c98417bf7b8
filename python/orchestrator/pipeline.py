"""``run(cfg)``: the config into the library's dataclasses once, then the stages in order."""
from __future__ import annotations

import json
import logging
import pathlib
import time

from omegaconf import DictConfig, OmegaConf

from orchestrator.build import ConfigError, Plan, build_plan
from orchestrator import stages as S
from orchestrator.report import write_report

log = logging.getLogger("orchestrator")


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
    plan = build_plan(c, base)
    if "monitor" in plan.stages:        # a camera's video: no other stage runs
        from orchestrator.monitor import stage_monitor
        return stage_monitor(plan, c["monitor"], out, base)["mean_reward"]
    return run_plan(plan, out)["metric"]


def _usable_start_method() -> None:
    """Under Hydra's joblib launcher a job runs in a loky worker whose start method is 'loky';
    spawned grandchildren (A3C workers, the fill pool) would then fail to set it. Use spawn."""
    import multiprocessing as mp
    if mp.get_start_method(allow_none=True) not in (None, "spawn", "fork", "forkserver"):
        mp.set_start_method("spawn", force=True)


def run_plan(plan: Plan, out: pathlib.Path) -> dict:
    _usable_start_method()
    rc = S.RunContext(plan, out)
    timings: dict[str, float] = {}
    rc.results["timings"] = timings
    t_all = time.perf_counter()
    log.info("run %s: stages %s, cache %s, output %s", plan.experiment, list(plan.stages),
             plan.cache_dir, out)
    steps = {"fill": S.stage_fill, "dataset": lambda r: r.dataset(), "segmenter": lambda r: r.segmenter(),
             "a3c": lambda r: r.a3c(), "evaluate": S.stage_evaluate, "sweep": S.stage_sweep}
    for name in S.__dict__.get("ORDER", ("fill", "dataset", "segmenter", "a3c", "evaluate", "sweep")):
        if name not in plan.stages:
            continue
        t0 = time.perf_counter()
        log.info("stage %s ...", name)
        rc.results["stages"][name] = steps[name](rc)
        timings[name] = time.perf_counter() - t0
    # stages pulled in as prerequisites are reported too
    for name in ("dataset", "segmenter", "a3c"):
        if name in rc._memo and name not in rc.results["stages"]:
            rc.results["stages"][name] = rc._memo[name]
    metrics = dict(rc.results["stages"].get("evaluate", {}).get("metrics", {}))
    if "sweep" in rc.results["stages"]:
        metrics["best_outlet_share"] = rc.results["stages"]["sweep"]["best_outlet_share"]
    metric = metrics.get(plan.metric, float("nan"))
    timings["total"] = time.perf_counter() - t_all
    if "report" in plan.stages:
        t0 = time.perf_counter()
        write_report(rc)
        timings["report"] = time.perf_counter() - t0
        write_report(rc)   # again, so the table shows the report's own time
    summary = {"experiment": plan.experiment, "metric_name": plan.metric, "metric": metric,
               "metrics": metrics, "timings": timings,
               "stages": {k: {kk: vv for kk, vv in v.items() if kk not in ("rows", "table4", "agreement")}
                          for k, v in rc.results["stages"].items()}}
    (out / "metrics.json").write_text(json.dumps(summary, indent=1, default=S._default), encoding="utf-8")
    log.info("run %s done in %.1f s: %s = %s", plan.experiment, timings["total"], plan.metric, metric)
    return summary


__all__ = ["run", "run_plan", "ConfigError"]
