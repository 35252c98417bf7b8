"""A3C across processes (article Section 2.2.5, Table 2), after pytorch-a3c's split.

The parent builds the shared :class:`~afrlift.control.net.ActorCritic` and
:class:`~afrlift.control.shared_adam.SharedAdam` (all state in shared memory), starts
``processes`` workers with the ``start_method`` context and then only watches: it drains the
workers' log queue into ``steps.csv``/``episodes.csv``, writes atomic checkpoints, and replaces a
worker that died (reported in ``events.jsonl`` and the summary; at most ``max_restarts`` times
per rank).

A checkpoint is taken with every worker between two episodes (each waits at its next episode
boundary until it is written) and every row the workers sent drained and flushed, so the
checkpoint and the logs agree: it stores the logs' lengths, and a resume cuts off the rows written
after it (the episodes they belong to are run again), so every episode appears once in
``episodes.csv`` and the optimizer has taken exactly the updates of the episodes logged. A run
directory is trained by one process at a time (a lock file), and the workers end with the parent
(:mod:`afrlift._parent_watch`), a ``kill -9`` of it included.

The workers themselves are :mod:`afrlift.control.a3c_worker`. The parent also shows every episode
as it arrives: a tqdm bar (``progress=True``) with the success rate and mean return of the last
``RECENT_EPISODES`` episodes, and, with ``A3CConfig.tensorboard``, the same figures and the losses
as TensorBoard scalars (:class:`afrlift.scalar_log.ScalarLog`, step = global episode).

Use::

    trainer = A3CTrainer(A3CConfig(processes=10, episodes_per_process=22), EnvFactory(...), "run")
    summary = trainer.train(resume=True)   # model in trainer.model, weights in run/model.pt
"""
from __future__ import annotations

import collections
import json
import os
import pathlib
import queue as queue_mod
import time
from typing import Callable

import numpy as np
import torch
import torch.multiprocessing as mp

from afrlift._atomic import atomic_path
from afrlift._cache_files import read_or_missing
from afrlift._locks import file_lock
from afrlift.control.a3c_config import A3CConfig
from afrlift.control.a3c_worker import run_worker, transfer_gradients  # noqa: F401 (public here)
from afrlift.control.checkpoint import load_checkpoint, save_checkpoint
from afrlift.control.logs import EPISODE_COLUMNS, STEP_COLUMNS, CsvLog, write_json
from afrlift.control.net import ActorCritic
from afrlift.control.shared_adam import SharedAdam
from afrlift.scalar_log import ScalarLog


LOGS = {"steps.csv": STEP_COLUMNS, "episodes.csv": EPISODE_COLUMNS}


class A3CTrainer:
    """Runs A3C into ``run_dir``: config.json, steps.csv, episodes.csv, events.jsonl,
    checkpoint.pt (atomic), model.pt (final weights, state_dict) and summary.json; with
    ``config.tensorboard``, TensorBoard scalars under ``run_dir/tensorboard``. ``progress``: a
    tqdm bar over the episodes with the recent success rate and mean return."""

    def __init__(self, config: A3CConfig, env_factory: Callable, run_dir: str | os.PathLike,
                 n_obs: int = 6, n_actions: int = 5, progress: bool = False) -> None:
        self.config = config
        self.progress = bool(progress)
        self.env_factory = env_factory
        self.run_dir = pathlib.Path(run_dir)
        self.n_obs, self.n_actions = n_obs, n_actions
        torch.manual_seed(config.seed)
        self.model = ActorCritic(n_obs, n_actions, config.hidden)
        self.model.share_memory()
        self.optimizer = SharedAdam(self.model.parameters(), lr=config.lr)

    @property
    def checkpoint_path(self) -> pathlib.Path:
        return self.run_dir / "checkpoint.pt"

    def _checkpoint_state(self, done, global_steps, global_episodes, states, deaths, run_name,
                  log_bytes) -> dict:
        return {"episodes_done": [int(v) for v in done], "global_steps": int(global_steps),
                "global_episodes": int(global_episodes), "states": sorted(states),
                "deaths": int(deaths), "run_name": run_name, "log_bytes": dict(log_bytes)}

    def train(self, resume: bool = True) -> dict:
        """Train until every rank has finished ``episodes_per_process`` episodes; returns the
        summary (also written to summary.json). With ``resume``, continue from checkpoint.pt
        (an unreadable one is moved aside and training starts afresh)."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        with file_lock(self.run_dir / "train.lock"):
            return self._train(resume)

    def _restore(self, resume: bool) -> dict | None:
        """The checkpoint's progress (model and optimizer loaded), the logs cut back to its
        rows; None, with the logs emptied, when training starts from the beginning."""
        ck = read_or_missing(self.checkpoint_path, load_checkpoint, "A3C checkpoint") if resume else None
        pr = ck["progress"] if ck is not None else None
        if pr is not None and len(pr["episodes_done"]) != self.config.processes:
            raise ValueError(f"checkpoint {self.checkpoint_path} was written with "
                             f"{len(pr['episodes_done'])} processes; A3CConfig.processes = "
                             f"{self.config.processes}")
        sizes = pr.get("log_bytes") if pr is not None else {name: 0 for name in LOGS}
        for name, size in (sizes or {}).items():  # older checkpoints: logs left as they are
            path = self.run_dir / name
            if path.exists() and path.stat().st_size > size:
                with open(path, "r+b") as fh:
                    fh.truncate(size)
        if ck is not None:
            self.model.load_state_dict(ck["model"])
            self.optimizer.load_state_dict(ck["optimizer"])
        return pr

    def _train(self, resume: bool) -> dict:
        cfg = self.config
        pr = self._restore(resume)
        supervisor = _Supervisor(self, pr)
        write_json(self.run_dir / "config.json",
                   {"run_name": supervisor.run_name, "a3c": cfg.to_dict(),
                    "resumed": bool(resume and supervisor.done_at_start != [0] * cfg.processes),
                    "env_factory": repr(self.env_factory)})
        supervisor.event("start", run_name=supervisor.run_name, episodes_done=supervisor.done_at_start)
        try:
            supervisor.supervise()
        finally:
            supervisor.close()
        with atomic_path(self.run_dir / "model.pt") as tmp:
            torch.save(self.model.state_dict(), tmp)
        summary = {"run_name": supervisor.run_name, "episodes": supervisor.global_episodes,
                   "env_steps": supervisor.global_steps, "optimizer_steps": self.optimizer.steps,
                   "distinct_states": len(supervisor.states),
                   "wall_s_since_start": time.perf_counter() - supervisor.t_start,
                   "worker_deaths": supervisor.deaths_before + len(supervisor.deaths),
                   "deaths_since_start": supervisor.deaths,
                   "episodes_done": [int(v) for v in supervisor.counter]}
        supervisor.event("end", **{k: v for k, v in summary.items() if k != "deaths_since_start"})
        supervisor.events.close()
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def snapshot(self, global_episodes: int) -> pathlib.Path:
        """The shared weights now, kept as ``snapshots/episode_<global_episodes>.pt``."""
        path = self.run_dir / "snapshots" / f"episode_{global_episodes:08d}.pt"
        path.parent.mkdir(exist_ok=True)
        with atomic_path(path) as tmp:
            torch.save(self.model.state_dict(), tmp)
        return path

    def _checkpoint(self, counter, global_steps, global_episodes, states, deaths, run_name,
                    log_bytes) -> None:
        save_checkpoint(self.checkpoint_path, self.model, self.optimizer,
                        self._checkpoint_state(counter.tolist(), global_steps, global_episodes,
                                               states, deaths, run_name, log_bytes))


RECENT_EPISODES = 20
"""Episodes over which the progress bar and the TensorBoard scalars average success and return."""


class _Supervisor:
    """The parent's side of one training supervisor: starts the workers, drains their rows into the
    logs (and the progress bar and TensorBoard scalars), replaces dead workers and takes the
    checkpoints. ``pr``: the checkpoint's progress, None for a fresh start."""

    def __init__(self, trainer: A3CTrainer, pr: dict | None) -> None:
        cfg = self.cfg = trainer.config
        self.trainer = trainer
        n = cfg.processes
        self.done_at_start = list(pr["episodes_done"]) if pr is not None else [0] * n
        self.global_steps = pr["global_steps"] if pr is not None else 0
        self.global_episodes = pr["global_episodes"] if pr is not None else 0
        self.states: set[str] = set(pr["states"]) if pr is not None else set()
        self.deaths_before = pr.get("deaths", 0) if pr is not None else 0
        run_name = cfg.run_name or f"a3c_seed{cfg.seed}_{time.strftime('%Y%m%d-%H%M%S')}"
        self.run_name = pr.get("run_name", run_name) if pr is not None else run_name
        self.ctx = mp.get_context(cfg.start_method)
        self.lock = self.ctx.Lock()
        # One log queue per worker process: a process that dies while its queue's feeder thread
        # holds the queue's write lock leaves that lock held for good, and on a shared queue every
        # other worker would then block on its next put (and at exit) for ever.
        self.queues: dict[int, object] = {}
        self.counter = torch.tensor(self.done_at_start, dtype=torch.int64).share_memory_()
        # checkpoint pauses: gate[0] is the pause asked for, gate[1] the last one lifted
        self.gate = torch.zeros(2, dtype=torch.int64).share_memory_()
        run_dir = trainer.run_dir
        self.logs = {name: CsvLog(run_dir / name, cols) for name, cols in LOGS.items()}
        self.events = open(run_dir / "events.jsonl", "a", encoding="utf-8")
        self.restarts = [0] * n
        self.deaths: list[dict] = []
        self.errors: dict[int, str] = {}
        self.procs: dict[int, mp.Process] = {}
        self.parked: set[int] = set()
        self.since_ck = 0
        self.next_snapshot = self._snapshot_after(self.global_episodes)
        self.recent: collections.deque = collections.deque(maxlen=RECENT_EPISODES)
        self.scalars = ScalarLog(run_dir / "tensorboard" if cfg.tensorboard else None)
        self.bar = _episode_bar(cfg, sum(self.done_at_start)) if trainer.progress else None
        self.t_start = time.perf_counter()

    def start(self, rank: int) -> None:
        cfg, counter = self.cfg, self.counter
        remaining = cfg.episodes_per_process - int(counter[rank])
        if remaining <= 0:
            return
        self.queues[rank] = self.ctx.Queue()
        t = self.trainer
        p = self.ctx.Process(target=run_worker, name=f"a3c-worker-{rank}",
                             args=(rank, self.restarts[rank], remaining, int(counter[rank]), cfg,
                                   t.env_factory, t.model, t.optimizer, self.lock,
                                   self.queues[rank], counter, self.gate))
        p.start()
        self.procs[rank] = p

    def retire(self, rank: int) -> None:
        # the worker has exited and its rows are drained: its queue goes with it
        q = self.queues.pop(rank, None)
        if q is not None:
            q.close()

    def event(self, kind: str, **kw) -> None:
        self.events.write(json.dumps({"event": kind, "time": time.time(), **kw}) + "\n")
        self.events.flush()

    def drain(self, timeout: float) -> int:
        """Every row waiting in the workers' queues; waits up to ``timeout`` for the first."""
        deadline = time.perf_counter() + timeout
        while True:
            got = 0
            for q in list(self.queues.values()):
                while True:
                    try:
                        row = q.get_nowait()
                    except queue_mod.Empty:
                        break
                    got += 1
                    self.handle(row)
            if got or time.perf_counter() >= deadline:
                return got
            time.sleep(0.005)

    def handle(self, row: dict) -> None:
        kind = row.pop("kind")
        if kind == "step":
            self.global_steps += 1
            row["global_step"] = self.global_steps
            self.logs["steps.csv"].write(row)
        elif kind == "episode":
            self.global_episodes += 1
            self.states.update(row.pop("states", []))
            row["global_episode"] = self.global_episodes
            self.logs["episodes.csv"].write(row)
            self.since_ck += 1
            self.show(row)
        elif kind == "parked":
            if row["gen"] == int(self.gate[0]):
                self.parked.add(row["rank"])
        elif kind == "error":
            self.errors[row["rank"]] = row["traceback"]

    def show(self, row: dict) -> None:
        """An episode into the progress bar and the TensorBoard scalars."""
        self.recent.append((bool(row["success"]), float(row["return"])))
        success = float(np.mean([s for s, _ in self.recent]))
        ret = float(np.mean([r for _, r in self.recent]))
        step = self.global_episodes
        for tag, value in (("a3c/episode_return", row["return"]), ("a3c/episode_steps", row["steps"]),
                           ("a3c/success_rate_recent", success), ("a3c/return_recent", ret),
                           ("a3c/final_speed", row["final_speed"]),
                           ("losses/policy", row["loss_policy"]), ("losses/value", row["loss_value"]),
                           ("losses/total", row["loss_total"])):
            if value is not None:
                self.scalars.add(tag, value, step)
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(success=f"{success:.2f}", ret=f"{ret:.1f}", refresh=False)

    def checkpoint(self) -> None:
        with self.lock:
            self.trainer._checkpoint(self.counter, self.global_steps, self.global_episodes,
                                     self.states, self.deaths_before + len(self.deaths),
                                     self.run_name, {n: log.sync() for n, log in self.logs.items()})
            # between episodes like the checkpoint, so a snapshot is of whole episodes' updates
            if self.next_snapshot is not None and (self.global_episodes >= self.next_snapshot
                                                   or not self.procs):
                self.trainer.snapshot(self.global_episodes)
                self.next_snapshot = self._snapshot_after(self.global_episodes)
        self.scalars.flush()

    def _snapshot_after(self, episodes: int) -> int | None:
        """The next multiple of ``snapshot_every`` above ``episodes`` (None: no snapshots)."""
        every = self.cfg.snapshot_every
        return (episodes // every + 1) * every if every else None

    def reap(self, rank: int, p) -> None:
        """A worker that has exited: done, or reported dead and replaced."""
        cfg = self.cfg
        p.join()
        self.drain(0.0)
        self.retire(rank)
        del self.procs[rank]
        self.parked.discard(rank)
        if p.exitcode == 0 and int(self.counter[rank]) >= cfg.episodes_per_process:
            return
        info = {"rank": rank, "exitcode": p.exitcode, "episodes_done": int(self.counter[rank]),
                "restart": self.restarts[rank], "traceback": self.errors.pop(rank, None)}
        self.deaths.append(info)
        self.event("worker_died", **info)
        if not self.lock.acquire(timeout=cfg.lock_timeout_s):
            # no legitimate update holds the lock this long: the dead worker did
            self.lock.release()
            self.event("lock_released", rank=rank)
        else:
            self.lock.release()
        if self.restarts[rank] >= cfg.max_restarts:
            raise RuntimeError(f"A3C worker {rank} died {self.restarts[rank] + 1} times "
                               f"(A3CConfig.max_restarts = {cfg.max_restarts}); "
                               f"last exit code {p.exitcode}: {info['traceback']}")
        self.restarts[rank] += 1
        self.start(rank)
        self.event("worker_replaced", rank=rank, restart=self.restarts[rank])

    def supervise(self) -> None:
        """Start every worker and watch them until all have finished their budget."""
        gate = self.gate
        for r in range(self.cfg.processes):
            self.start(r)
        while self.procs:
            self.drain(0.05)
            for rank, p in list(self.procs.items()):
                if not p.is_alive():
                    self.reap(rank, p)
            if int(gate[0]) > int(gate[1]):
                # pausing: checkpoint once every live worker is parked between episodes
                if set(self.procs) <= self.parked:
                    self.checkpoint()
                    self.since_ck = 0
                    self.parked.clear()
                    gate[1] = gate[0]
            elif self.procs and (self.since_ck >= self.cfg.checkpoint_every or (
                    self.next_snapshot is not None and self.global_episodes >= self.next_snapshot)):
                gate[0] += 1
        self.drain(0.0)
        self.checkpoint()

    def close(self) -> None:
        self.gate[1] = self.gate[0]
        for p in self.procs.values():
            p.terminate()
            p.join()
        for q in self.queues.values():
            q.close()
        for log in self.logs.values():
            log.close()
        self.scalars.close()
        if self.bar is not None:
            self.bar.close()


def _episode_bar(cfg: A3CConfig, done: int):
    from tqdm import tqdm
    return tqdm(total=cfg.processes * cfg.episodes_per_process, initial=done, desc="a3c",
                unit="episode", dynamic_ncols=True)


def load_model(path: str | os.PathLike, hidden: int = 32, n_obs: int = 6,
               n_actions: int = 5) -> ActorCritic:
    """An ActorCritic from model.pt or checkpoint.pt (weights_only loading)."""
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
        state = obj["model"] if isinstance(obj, dict) and "model" in obj and "version" in obj else obj
        model = ActorCritic(n_obs, n_actions, hidden)
        model.load_state_dict(state)
    except Exception as exc:  # torch raises several types for a damaged or foreign file
        raise ValueError(f"A3C model {os.fspath(path)!r} is unreadable or not an ActorCritic("
                         f"n_obs={n_obs}, n_actions={n_actions}, hidden={hidden}): "
                         f"{type(exc).__name__}: {exc}") from exc
    return model


def load_for_env(path: str | os.PathLike, env, hidden: int = 32) -> ActorCritic:
    """:func:`load_model` with the observation and action sizes of ``env`` (an EnvConfig)."""
    return load_model(path, hidden=hidden, n_obs=env.n_obs, n_actions=env.n_actions)
