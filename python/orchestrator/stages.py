"""The stages of a run, in order: fill -> dataset -> segmenter -> a3c -> evaluate -> sweep -> report.

Each stage reads what the stages before it produced and is cached by content under
``plan.cache_dir``: the outcome store (records by request hash), datasets (by the records and
render settings), segmenter checkpoints (by training config and dataset), masks (by record and
network), A3C runs (by every config that changes what the agent sees). A rerun recomputes only
what changed, and an interrupted stage resumes (records are atomic; datasets are built under a
temporary name and renamed; segmenter training and A3C resume from their checkpoints).

:class:`RunContext` holds the plan, the output directory and the stages' results; the
prerequisites of a stage are memoised getters (``rc.dataset()``, ``rc.segmenter()``, ...), so a
stage asked for alone still gets what it needs, from the cache where it can.
"""
from __future__ import annotations

import dataclasses
import json
import logging
import multiprocessing as mp
import os
import pathlib
import shutil
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from afrlift._atomic import write_text_atomic
from afrlift.control.context import ElevatorContext
from afrlift.vision._files import sha256_file
from orchestrator.adapters import RecordMasks, RenderSpec, StoreMeasure, content_key
from orchestrator.build import Plan

log = logging.getLogger("orchestrator")

RESUMABLE_TRAIN_KEYS = ("time_limit_s", "progress", "patience", "num_threads")
A3C_NON_RESULT_KEYS = ("run_name", "log_every_step", "checkpoint_every", "lock_timeout_s",
                       "max_restarts", "start_method")


def _tqdm(it, plan: Plan, **kw):
    if not plan.progress:
        return it
    from tqdm import tqdm
    return tqdm(it, **kw)


def _json(path: pathlib.Path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=1, default=_default))


def _default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, pathlib.Path):
        return str(o)
    if dataclasses.is_dataclass(o):
        return dataclasses.asdict(o)
    return str(o)


def _measure_one(measure: StoreMeasure, context: ElevatorContext, speed: float) -> tuple[float, float]:
    t0 = time.perf_counter()
    try:
        measure(context, speed)
    except Exception as exc:  # library exceptions need not pickle (DemError does not): re-raise as text
        import traceback
        raise RuntimeError(f"measurement of {context.key} at {speed} m/s failed: "
                           f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}") from None
    return speed, time.perf_counter() - t0


class RunContext:
    """A run's plan, its output directory and what the stages produced."""

    def __init__(self, plan: Plan, out_dir: str | os.PathLike) -> None:
        self.plan = plan
        self.out = pathlib.Path(out_dir)
        self.figs = self.out / "figures"
        self.figs.mkdir(parents=True, exist_ok=True)
        self.measure = StoreMeasure.from_plan(plan)
        self.results: dict = {"experiment": plan.experiment, "stages": {}}
        self._memo: dict = {}

    # ---- what the stages need ------------------------------------------------------------
    def sweep_grid(self, step: float) -> np.ndarray:
        env = self.plan.env
        n = int(round((env.speed_max - env.speed_min) / step))
        return np.round(env.speed_min + step * np.arange(n + 1), 6)

    def baseline_grid(self, context: ElevatorContext) -> np.ndarray:
        ev = self.plan.evaluation
        step = ev["sweep_step"] if context in self.plan.training_contexts else ev["random_sweep_step"]
        return self.sweep_grid(step)

    def sweep_context(self) -> ElevatorContext:
        p = self.plan
        return ElevatorContext(p.sweep["material"], tuple(p.psd.mass_fractions()),
                               p.infeed.value if p.infeed.unit == "m/s" else 0.5)

    def train_states(self) -> list[tuple[ElevatorContext, float]]:
        """The (context, speed) states whose records feed the dataset: every grid speed of the
        discrete training contexts, else the evaluation scenarios' sweep grids."""
        if self.plan.env.two_action and self.plan.training_contexts:  # speed x infeed grid
            from orchestrator import infeed_stage
            return infeed_stage.train_states(self)
        if self.plan.training_contexts:
            return [(c, float(v)) for c in self.plan.training_contexts for v in self.plan.env.grid()]
        k = self.plan.fill.get("sampled_contexts", 0)
        if k:
            rng = np.random.default_rng([self.plan.seed, 11])
            ctxs = list(dict.fromkeys(self.plan.contexts.sample(rng) for _ in range(k)))
            return [(c, float(v)) for c in ctxs for v in self.plan.env.grid()]
        return [(s.context, float(v)) for s in self.plan.scenarios for v in self.baseline_grid(s.context)]

    def render_spec(self, style: str = "training", shifted_bank: bool = False, seed_offset: int = 0) -> RenderSpec:
        d = self.plan.vision["data"]
        return RenderSpec(width=d["width"], height=d["height"],
                          sprites_per_material=d["shifted_sprites"] if shifted_bank else d["sprites_per_material"],
                          sprite_seed=d["seed"] + (1000 if shifted_bank else 0),
                          sprite_cache=str(self.plan.cache_dir / "vision" / "sprites"),
                          photos=() if shifted_bank else tuple(sorted(d["photos"].items())),
                          style=style, seed=d["seed"] + seed_offset)

    def truth_masks(self) -> RecordMasks:
        return RecordMasks("truth", self.render_spec(), str(self.plan.cache_dir / "masks"))

    def masks(self) -> RecordMasks:
        """The masks the reward sees (vision.mask_source)."""
        if self.plan.vision["mask_source"] == "truth":
            return self.truth_masks()
        seg = self.segmenter()
        return RecordMasks("segmenter", self.render_spec(), str(self.plan.cache_dir / "masks"),
                           checkpoint=str(seg["checkpoint"]), checkpoint_sha256=seg["checkpoint_sha256"])

    def memo(self, name, fn):
        if name not in self._memo:
            self._memo[name] = fn()
        return self._memo[name]

    def dataset(self) -> dict:
        return self.memo("dataset", lambda: stage_dataset(self))

    def segmenter(self) -> dict:
        return self.memo("segmenter", lambda: stage_segmenter(self))

    def a3c(self) -> dict:
        return self.memo("a3c", lambda: stage_a3c(self))

    def env_factory(self):
        from afrlift.control import EnvFactory
        return EnvFactory(self.measure, self.masks(), self.plan.contexts, self.plan.env)


# ---- fill ---------------------------------------------------------------------------------
def stage_fill(rc: RunContext) -> dict:
    """Simulate every record a later stage needs that the store lacks, ``fill.workers`` at once."""
    p = rc.plan
    states: list[tuple[ElevatorContext, float]] = []
    if p.fill["train_grid"] and ({"dataset", "segmenter", "a3c", "evaluate"} & set(p.stages)):
        states += rc.train_states()
    if p.fill["eval_sweeps"] and "evaluate" in p.stages:
        for s in p.scenarios:
            if p.env.two_action:
                from orchestrator import infeed_stage
                states += infeed_stage.sweep_states(rc, s.context)
                continue
            states += [(s.context, float(v)) for v in rc.baseline_grid(s.context)]
    if "sweep" in p.stages:
        states += [(rc.sweep_context(), float(v)) for v in p.sweep["speeds"]]
    unique: dict[str, tuple[ElevatorContext, float]] = {}
    for ctx, v in states:
        unique.setdefault(rc.measure.request(ctx, v).key(), (ctx, v))
    missing = [s for k, s in unique.items() if not rc.measure.cached(*s)]
    missing.sort(key=lambda s: s[1])            # slow (low-speed, full-bucket) records first
    log.info("fill: %d states needed, %d in the store, %d to simulate with %d workers",
             len(unique), len(unique) - len(missing), len(missing), p.fill["workers"])
    t0 = time.perf_counter()
    walls = []
    if missing:
        workers = min(p.fill["workers"], len(missing))
        if workers == 1:
            for ctx, v in _tqdm(missing, p, desc="fill outcome store", unit="record"):
                walls.append(_measure_one(rc.measure, ctx, v)[1])
        else:
            with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
                futs = [pool.submit(_measure_one, rc.measure, ctx, v) for ctx, v in missing]
                for f in _tqdm(as_completed(futs), p, total=len(futs), desc="fill outcome store",
                               unit="record"):
                    walls.append(f.result()[1])
    out = {"states": len(unique), "cached": len(unique) - len(missing), "simulated": len(missing),
           "wall_s": time.perf_counter() - t0,
           "record_wall_s_mean": float(np.mean(walls)) if walls else float("nan")}
    log.info("fill: done in %.1f s (%d simulated)", out["wall_s"], len(missing))
    return out


# ---- dataset ------------------------------------------------------------------------------
def _cycle(frames: list, n: int, seed: int) -> list:
    if not frames:
        raise ValueError("no window frames in the records: the dataset needs at least one")
    order = np.random.default_rng([seed, 7]).permutation(len(frames))
    return [frames[order[k % len(frames)]] for k in range(n)]


def _build_once(root: pathlib.Path, build) -> pathlib.Path:
    """A verified dataset at ``root``, else built under a temporary name and renamed."""
    from afrlift.vision.dataset import DatasetError, load_manifest
    try:
        load_manifest(root)
        return root
    except DatasetError:
        if root.exists():
            shutil.rmtree(root)
    tmp = root.with_name(f"{root.name}.tmp{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    build(tmp)
    try:
        os.rename(tmp, root)
    except OSError:                      # another process finished first: keep theirs
        shutil.rmtree(tmp, ignore_errors=True)
    return root


def stage_dataset(rc: RunContext) -> dict:
    """Train / test / shifted segmentation sets rendered from the records' window frames
    (split by record), cached by the record keys and the render settings."""
    from afrlift.vision import StyleRanges, build_dataset
    p = rc.plan
    d = p.vision["data"]
    t0 = time.perf_counter()
    recs = [rc.measure(ctx, v) for ctx, v in _tqdm(rc.train_states(), p, desc="load records",
                                                      unit="record", leave=False)]
    recs.sort(key=lambda r: r.key)
    order = np.random.default_rng([d["seed"], 3]).permutation(len(recs))
    n_test = max(1, int(round(d["test_record_fraction"] * len(recs)))) if len(recs) > 1 else 0
    test_ids = set(order[:n_test].tolist())
    train_recs = [r for k, r in enumerate(recs) if k not in test_ids] or recs
    test_recs = [r for k, r in enumerate(recs) if k in test_ids] or recs
    spec, sspec = rc.render_spec(), rc.render_spec("shifted", shifted_bank=True, seed_offset=1000)
    key = content_key({"train": [r.key for r in train_recs], "test": [r.key for r in test_recs],
                       "render": spec.key_dict(), "shifted": sspec.key_dict(),
                       "n": [d["train_images"], d["test_images"], d["shifted_images"]], "v": 1})
    root = p.cache_dir / "vision" / "datasets" / key
    root.mkdir(parents=True, exist_ok=True)
    frames = lambda rs: [(f, r.window) for r in rs for f in r.frames]  # noqa: E731
    cached = (root / "train" / "manifest.json").exists() and (root / "shifted" / "manifest.json").exists()
    bank = spec.bank()
    common = dict(width=d["width"], height=d["height"], progress=p.progress)
    _build_once(root / "train", lambda out: build_dataset(
        _cycle(frames(train_recs), d["train_images"], d["seed"]), out, bank=bank, seed=d["seed"],
        test_fraction=0.0, name=f"train-{key}", **common))
    _build_once(root / "test", lambda out: build_dataset(
        _cycle(frames(test_recs), d["test_images"], d["seed"] + 1), out, bank=bank,
        seed=d["seed"] + 1, test_fraction=1.0, name=f"test-{key}", **common))
    _build_once(root / "shifted", lambda out: build_dataset(
        _cycle(frames(test_recs), d["shifted_images"], d["seed"] + 2), out, bank=sspec.bank(),
        seed=d["seed"] + 1000, style=StyleRanges.shifted(), test_fraction=1.0,
        name=f"shifted-{key}", **common))
    out = {"key": key, "root": str(root), "records_train": len(train_recs),
           "records_test": len(test_recs), "frames_train": len(frames(train_recs)),
           "frames_test": len(frames(test_recs)), "images": [d["train_images"], d["test_images"],
                                                            d["shifted_images"]],
           "cached": cached, "wall_s": time.perf_counter() - t0}
    log.info("dataset %s: %d/%d/%d images from %d+%d records (%s, %.1f s)", key, *out["images"],
             len(train_recs), len(test_recs), "cached" if cached else "built", out["wall_s"])
    return out


# ---- segmenter ----------------------------------------------------------------------------
def stage_segmenter(rc: RunContext) -> dict:
    """Train the configured network (Table 1) on the dataset, resumable and cached by content;
    score the best checkpoint on the test and shifted sets (Table 3); plot Figs. 14-18."""
    from afrlift.vision import Segmenter, SegmentationDataset, segmentation_scores, train
    from afrlift.vision.dataset import load_arrays, load_manifest
    p = rc.plan
    ds = rc.dataset()
    root = pathlib.Path(ds["root"])
    cfg = p.train
    key = content_key({"train": {k: v for k, v in cfg.to_dict().items() if k not in RESUMABLE_TRAIN_KEYS},
                       "data": ds["key"], "v": 1})
    out = p.cache_dir / "vision" / "segmenter" / key
    final = out / "final.json"
    t0 = time.perf_counter()
    cached = final.exists()
    if not cached:
        k = cfg.median_ksize
        res = train(cfg, SegmentationDataset(root / "train", "train", median_ksize=k),
                    SegmentationDataset(root / "test", "test", median_ksize=k), out,
                    extra_sets={"shifted": SegmentationDataset(root / "shifted", "test", median_ksize=k)},
                    resume=True)
        seg = Segmenter.from_checkpoint(res.best_checkpoint, num_threads=cfg.num_threads)
        table3 = {}
        for name in ("test", "shifted"):
            x, y = load_arrays(load_manifest(root / name), "test")
            table3[name] = segmentation_scores(seg.predict(x), y).to_dict()
        _json(final, {"table3": table3, "best_dice": res.best_dice, "best_epoch": res.best_epoch,
                      "epochs_run": res.epochs_run, "stopped_because": res.stopped_because,
                      "train_seconds": res.train_seconds, "n_parameters": res.n_parameters,
                      "amp": res.amp, "model": cfg.model, "train_config": cfg.to_dict()})
    info = json.loads(final.read_text())
    best = out / "best.pt"
    info.update(key=key, dir=str(out), checkpoint=str(best), checkpoint_sha256=sha256_file(best),
                cached=cached, wall_s=time.perf_counter() - t0)
    fig_a, fig_b = ("fig14_unet_loss.png", "fig15_unet_dice.png") if cfg.model == "unet" else \
        ("fig16_transunet_loss.png", "fig17_transunet_dice.png")
    for src, dst in (("loss.png", fig_a), ("dice.png", fig_b)):
        if (out / src).exists():
            shutil.copyfile(out / src, rc.figs / dst)
    info["figures"] = [fig_a, fig_b]
    _fig18(rc, root, best, cfg)
    info["figures"].append("fig18_samples.png")
    _fig19(rc, root, best, cfg)
    info["figures"].append("fig19_shifted.png")
    if (out / "history.json").exists():
        shutil.copyfile(out / "history.json", rc.out / "segmenter_history.json")
    _link_or_copy(best, rc.out / "segmenter" / "best.pt")
    log.info("segmenter %s: %s, test dice %.4f, shifted dice %.4f (%s, %.1f s)", key, cfg.model,
             info["table3"]["test"]["dice"], info["table3"]["shifted"]["dice"],
             "cached" if cached else "trained", info["wall_s"])
    return info


def _link_or_copy(src: pathlib.Path, dst: pathlib.Path) -> None:
    """Put a cached artifact into the run directory (a hard link where the file system allows)."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    if dst.exists():
        dst.unlink()
    try:
        os.link(src, dst)
    except OSError:
        shutil.copyfile(src, dst)


def _samples_figure(rc, root, best, cfg, split_dir: str, n: int, path: pathlib.Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from afrlift.vision import Segmenter
    from afrlift.vision.dataset import load_arrays, load_manifest
    x, y = load_arrays(load_manifest(root / split_dir), "test")
    cov = y.reshape(len(y), -1).mean(1)
    ids = np.argsort(-cov)[:max(1, n)]
    pred = Segmenter.from_checkpoint(best, num_threads=cfg.num_threads).predict(x[ids])
    fig, axes = plt.subplots(len(ids), 3, figsize=(9, 2.0 * len(ids)), squeeze=False)
    for r, i in enumerate(ids):
        for c, (img, t) in enumerate(((x[i], "image"), (y[i], "ground truth"),
                                      (pred[r], f"{cfg.model.upper()} prediction"))):
            axes[r, c].imshow(img, cmap=None if img.ndim == 3 else "gray")
            axes[r, c].set_title(t, fontsize=9)
            axes[r, c].axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _fig18(rc, root, best, cfg) -> None:
    _samples_figure(rc, root, best, cfg, "test", rc.plan.vision["samples"], rc.figs / "fig18_samples.png",
                    "Fig. 18 analogue: synthetic test samples")


def _fig19(rc, root, best, cfg) -> None:
    _samples_figure(rc, root, best, cfg, "shifted", rc.plan.vision["samples"], rc.figs / "fig19_shifted.png",
                    "Fig. 19 stand-in: shifted set (unseen sprites, paint, light, blur), not real photos")


def precompute_masks(rc: RunContext, masks: RecordMasks) -> int:
    """Masks of every training-state record into the cache (so A3C workers only read them)."""
    n = 0
    for ctx, v in _tqdm(rc.train_states(), rc.plan, desc=f"masks ({masks.source})", unit="record",
                        leave=False):
        if rc.measure.cached(ctx, v):
            masks(rc.measure(ctx, v))
            n += 1
    return n


# ---- A3C ----------------------------------------------------------------------------------
def stage_a3c(rc: RunContext) -> dict:
    """A3C on the environment served by the outcome store and the masks (Table 2), cached by
    everything that changes what the agent experiences; resumes from its checkpoint."""
    from afrlift.control.a3c import A3CTrainer
    p = rc.plan
    masks = rc.masks()
    t0 = time.perf_counter()
    n_masks = precompute_masks(rc, masks)
    factory = rc.env_factory()
    key = content_key({"a3c": {k: v for k, v in p.a3c.to_dict().items() if k not in A3C_NON_RESULT_KEYS},
                       "env": dataclasses.asdict(p.env), "contexts": repr(p.contexts),
                       "measure": {"scene": p.scene.to_dict(),
                                   "materials": {k: m.to_dict() for k, m in p.materials.items()},
                                   "dem": dataclasses.asdict(p.dem), "seed": p.seed,
                                   "radii": list(p.psd.radii)},
                       "masks": masks.key, "v": 1})
    run_dir = p.cache_dir / "a3c" / key
    summary_path = run_dir / "summary.json"
    budget = [p.a3c.episodes_per_process] * p.a3c.processes
    cached = summary_path.exists() and json.loads(summary_path.read_text()).get("episodes_done") == budget
    if not cached:
        cfg = dataclasses.replace(p.a3c, run_name=p.a3c.run_name or f"{p.experiment}-{key}")
        log.info("a3c %s: %d processes x %d episodes", key, cfg.processes, cfg.episodes_per_process)
        A3CTrainer(cfg, factory, run_dir, n_actions=p.env.n_actions).train(resume=True)
    summary = json.loads(summary_path.read_text())
    a3c_out = rc.out / "a3c"
    a3c_out.mkdir(exist_ok=True)
    for name in ("steps.csv", "episodes.csv", "summary.json", "config.json", "events.jsonl", "model.pt"):
        if (run_dir / name).exists():
            shutil.copyfile(run_dir / name, a3c_out / name)
    from afrlift.control import plots
    plots.fig20_reward(run_dir / "steps.csv", rc.figs / "fig20_reward.png")
    plots.fig21_22_losses(run_dir / "episodes.csv", rc.figs / "fig21_total_loss.png",
                          rc.figs / "fig22_policy_value_loss.png")
    eps = _read_csv(run_dir / "episodes.csv")
    last = eps[-max(1, len(eps) // 5):]
    out = {"key": key, "dir": str(run_dir), "cached": cached, "summary": summary,
           "masks_key": masks.key, "masks_precomputed": n_masks,
           "train_success_last20pct": float(np.mean([r["success"] in ("True", "1", "true") for r in last]))
           if last else float("nan"),
           "wall_s": time.perf_counter() - t0,
           "figures": ["fig20_reward.png", "fig21_total_loss.png", "fig22_policy_value_loss.png"]}
    log.info("a3c %s: %s episodes, %s env steps, %s distinct states (%s, %.1f s)", key,
             summary.get("episodes"), summary.get("env_steps"), summary.get("distinct_states"),
             "cached" if cached else "trained", out["wall_s"])
    return out


def _read_csv(path) -> list[dict]:
    from afrlift.control.logs import read_csv
    return read_csv(path) if pathlib.Path(path).exists() else []


# ---- evaluation ---------------------------------------------------------------------------
def stage_evaluate(rc: RunContext) -> dict:
    """Greedy agent on Table 4 and the random scenarios; brute-force sweep and golden-section
    search beside it; Table 4, Figs. 23-26; reward agreement of segmenter vs ground truth."""
    from afrlift.control.a3c import load_model
    from afrlift.control.baselines import brute_force_sweep, golden_section_search
    from afrlift.control.evaluate import comparison_rows, run_greedy
    from afrlift.control import plots
    p = rc.plan
    if p.env.two_action:  # speed x infeed: the 2-D baselines
        from orchestrator import infeed_stage
        return infeed_stage.stage_evaluate(rc)
    t0 = time.perf_counter()
    a3c = rc.a3c()
    model = load_model(pathlib.Path(a3c["dir"]) / "model.pt", hidden=p.a3c.hidden,
                       n_actions=p.env.n_actions)
    model.eval()
    env = rc.env_factory()()
    traces = [run_greedy(model, env, s) for s in _tqdm(p.scenarios, p, desc="evaluate agent",
                                                       unit="scenario")]
    ev = env.unwrapped.evaluator
    sweeps, searches = [], []
    for tr in _tqdm(traces, p, desc="baselines", unit="scenario"):
        grid = rc.baseline_grid(tr.scenario.context)
        sweeps.append(brute_force_sweep(ev, tr.scenario.context, grid))
        searches.append(golden_section_search(ev, tr.scenario.context, grid))
    steps = [abs(a) for a in p.env.actions if a != 0]
    rows = comparison_rows(traces, sweeps, searches, agent_step=max(steps), smallest_step=min(steps))
    ev_dir = rc.out / "evaluation"
    ev_dir.mkdir(exist_ok=True)
    _json(ev_dir / "traces.json", [t.to_dict() for t in traces])
    _json(ev_dir / "sweeps.json", [s.to_dict() for s in sweeps])
    _json(ev_dir / "searches.json", [s.to_dict() for s in searches])
    plots.write_table(rows, ev_dir / "comparison.csv", ev_dir / "comparison.html",
                      caption="Agent vs brute-force sweep and golden-section search")
    t4 = [t for t in traces if t.scenario.name.startswith("table4")]
    figures = []
    if t4:
        plots.write_table(plots.table4_rows(t4), ev_dir / "table4.csv", ev_dir / "table4.html",
                          caption="Table 4 (this run)")
        for tr in t4:
            mat = tr.scenario.context.material
            n_a, n_b = ("fig23", "fig24") if mat == "wood" else ("fig25", "fig26")
            plots.fig23_trace(tr, rc.figs / f"{n_a}_{mat}_trace.png")
            _snapshots(rc, tr, rc.figs / f"{n_b}_{mat}_snapshots.png")
            figures += [f"{n_a}_{mat}_trace.png", f"{n_b}_{mat}_snapshots.png"]
    for tr in [t for t in traces if not t.scenario.name.startswith("table4")][:4]:
        plots.fig23_trace(tr, rc.figs / f"trace_{tr.scenario.name}.png")
        figures.append(f"trace_{tr.scenario.name}.png")
    agreement = _agreement(rc) if p.vision["mask_source"] == "segmenter" else None
    n = len(rows)

    def row_mean(key: str) -> float:
        return float(np.mean([r[key] for r in rows])) if n else float("nan")
    metrics = {"success_rate": row_mean("agent_success"),
               "within_one_step": row_mean("within_one_step"),
               "within_smallest_step": row_mean("within_smallest_step"),
               "within_one_step_of_lowest_success": row_mean("within_one_step_of_lowest_success"),
               "mean_outlet_share": row_mean("agent_outlet_share"),
               "sweep_success_rate": float(np.mean([bool(np.any(s.success)) for s in sweeps])) if n else float("nan"),
               "search_success_rate": float(np.mean([s.success for s in searches])) if n else float("nan"),
               "scenarios": n}
    out = {"rows": rows, "table4": plots.table4_rows(t4) if t4 else [], "metrics": metrics,
           "agreement": agreement, "figures": figures, "distinct_states": len(ev.distinct),
           "wall_s": time.perf_counter() - t0}
    log.info("evaluate: success %.2f, within one step %.2f over %d scenarios (%.1f s)",
             metrics["success_rate"], metrics["within_one_step"], n, out["wall_s"])
    return out


def _snapshots(rc: RunContext, trace, path: pathlib.Path) -> None:
    """Figs. 24/26: one frame per distinct speed of the trace, rendered, with the regions."""
    from afrlift.control import plots
    from afrlift.reward import regions_for_mask
    k = rc.plan.evaluation["snapshots"]
    speeds = list(dict.fromkeys(round(v, 6) for v in trace.speeds))
    if len(speeds) > k:
        speeds = [speeds[int(round(i))] for i in np.linspace(0, len(speeds) - 1, k)]
    masks = rc.masks()
    renderer = masks.images_and_truth
    images, shown, regions, seg = [], [], None, []
    for v in speeds:
        rec = rc.measure(trace.scenario.context, v)
        if not rec.frames:
            continue
        j = int(np.argmax([len(f) for f in rec.frames]))
        imgs, _ = renderer(rec)
        images.append(imgs[j])
        seg.append(masks(rec)[j])
        shown.append(v)
        regions = regions_for_mask(rec.window, imgs[j].shape[:2])
    if images:
        plots.fig24_snapshots(images, regions, shown, path, masks=seg)


def _agreement(rc: RunContext) -> dict:
    from afrlift.reward import reward_agreement
    p = rc.plan
    states = [s for s in rc.train_states() if rc.measure.cached(*s)]
    k = p.evaluation["agreement_records"]
    if len(states) > k:
        states = [states[int(round(i))] for i in np.linspace(0, len(states) - 1, k)]
    recs = [rc.measure(c, v) for c, v in states]
    if not recs:
        return {}
    a = reward_agreement(recs, rc.masks(), rc.truth_masks(), p.reward)
    d = a.to_dict()
    d["speeds"] = [r.speed for r in recs]
    return d


# ---- Appendix A sweep ---------------------------------------------------------------------
def stage_sweep(rc: RunContext) -> dict:
    """Appendix A: m_i, m_o and the window share outside the red region against belt speed."""
    from afrlift.control import plots
    from afrlift.reward import record_reward
    p = rc.plan
    t0 = time.perf_counter()
    ctx = rc.sweep_context()
    masks = rc.masks() if ("segmenter" in p.stages and p.vision["mask_source"] == "segmenter") \
        else rc.truth_masks()
    rows = []
    for v in _tqdm(p.sweep["speeds"], p, desc="Appendix A sweep", unit="speed"):
        r = rc.measure(ctx, v)
        t = record_reward(r, masks(r), p.reward)
        rows.append({"speed": float(v), "m_i": r.m_i, "m_o": r.m_o, "outlet_share": r.outlet_share,
                     "fallback_share": r.fallback_share, "hood_share": r.hood_share,
                     "window_share": t.share, "red_fraction": t.red_fraction, "reward": t.reward,
                     "branch": t.branch, "record_wall_s": r.wall_seconds, "key": r.key})
    d = rc.out / "sweep"
    d.mkdir(exist_ok=True)
    plots.write_table(rows, d / "sweep.csv", d / "sweep.html",
                      caption=f"Appendix A: {ctx.material}, PSD {ctx.psd}")
    fig = "figA1_wood_sweep.png" if ctx.material == "wood" else f"figA2_{ctx.material}_sweep.png"
    _sweep_plot(rows, rc.figs / fig, f"{ctx.material}, PSD " + "/".join(f"{100 * q:.0f}" for q in ctx.psd)
                + f" % ({masks.source} masks)")
    best = max(rows, key=lambda r: r["outlet_share"])
    out = {"rows": rows, "figures": [fig], "mask_source": masks.source,
           "best_outlet_share": best["outlet_share"], "best_speed": best["speed"],
           "wall_s": time.perf_counter() - t0}
    log.info("sweep: best outlet share %.3f at %.2f m/s", best["outlet_share"], best["speed"])
    return out


def _sweep_plot(rows, path, title) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = [r["speed"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(v, [r["m_i"] for r in rows], "s-", color="C2", label="inlet m_i")
    ax.plot(v, [r["m_o"] for r in rows], "^-", color="C3", label="outlet m_o")
    ax.set(xlabel="belt speed [m/s]", ylabel="mass per bucket [kg]", title=title)
    ax2 = ax.twinx()
    ax2.plot(v, [100 * r["window_share"] for r in rows], "o--", color="C0",
             label="segmentation outside red [%]")
    ax2.plot(v, [100 * r["outlet_share"] for r in rows], "d:", color="C1", label="m_o / m_i [%]")
    ax2.set_ylabel("percent")
    ax2.set_ylim(-2, 102)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
