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

Each worker (rank k, seed ``seed + k``; a replacement adds ``processes * restart``) sets
``torch.set_num_threads(1)`` (one DEM thread per environment), builds its own environment from the
picklable ``env_factory``, and runs its budget of episodes: sync the local model from the shared
one, roll out up to ``n_steps`` steps, compute the losses (:mod:`afrlift.control.rollout`), clip
the local gradients, copy them explicitly onto the shared parameters and step the shared
optimizer, both under one lock.

Use::

    trainer = A3CTrainer(A3CConfig(processes=10, episodes_per_process=22), EnvFactory(...), "run")
    summary = trainer.train(resume=True)   # model in trainer.model, weights in run/model.pt
"""
from __future__ import annotations

import json
import os
import pathlib
import queue as queue_mod
import time
import traceback
from typing import Callable

import numpy as np
import torch
import torch.multiprocessing as mp

from afrlift._atomic import atomic_path
from afrlift._cache_files import read_or_missing
from afrlift._locks import file_lock
from afrlift._parent_watch import watch_parent
from afrlift.control.a3c_config import A3CConfig
from afrlift.control.checkpoint import load_checkpoint, save_checkpoint
from afrlift.control.logs import EPISODE_COLUMNS, STEP_COLUMNS, CsvLog, write_json
from afrlift.control.net import ActorCritic
from afrlift.control.rollout import a3c_losses
from afrlift.control.shared_adam import SharedAdam


def transfer_gradients(local: torch.nn.Module, shared: torch.nn.Module) -> None:
    """Copy the local model's gradients onto the shared model's parameters (new tensors each
    time, zeros where a local gradient is missing)."""
    for lp, sp in zip(local.parameters(), shared.parameters()):
        sp.grad = lp.grad.detach().clone() if lp.grad is not None else torch.zeros_like(sp)


LOGS = {"steps.csv": STEP_COLUMNS, "episodes.csv": EPISODE_COLUMNS}


def _wait_at_gate(rank: int, gate, log_q) -> None:
    """Between two episodes: if the parent asked for a pause (``gate[0]`` > ``gate[1]``), report
    "parked" (after every row sent so far, the queue being FIFO) and wait until it is lifted."""
    want = int(gate[0])
    if want > int(gate[1]):
        log_q.put({"kind": "parked", "rank": rank, "gen": want})
        while int(gate[1]) < want:
            time.sleep(0.005)


def _worker(rank: int, restart: int, episodes: int, episode_offset: int, cfg: A3CConfig,
            env_factory: Callable, shared: ActorCritic, optimizer: SharedAdam, lock,
            log_q, done_counter, gate) -> None:
    """One A3C worker: ``episodes`` episodes, then exit 0; any exception is reported and exits 1.
    ``gate``: shared (requested, lifted) pause numbers of the parent's checkpoints."""
    try:
        watch_parent()
        torch.set_num_threads(1)
        seed = cfg.seed + rank + cfg.processes * restart
        torch.manual_seed(seed)
        gen = torch.Generator().manual_seed(seed)
        env = env_factory()
        local = ActorCritic(shared.n_obs, shared.n_actions, shared.hidden)
        seen: set[str] = set()
        for ep in range(episodes):
            _wait_at_gate(rank, gate, log_q)
            new_states: list[str] = []
            t0 = time.perf_counter()
            obs, info = env.reset(seed=seed if ep == 0 else None)
            start_speed = float(info.get("speed", float("nan")))
            local.load_state_dict(shared.state_dict())
            buf_obs, buf_act, buf_rew = [], [], []
            ep_return, steps, updates = 0.0, 0, 0
            loss_sums = np.zeros(3)
            terminated = truncated = False
            while True:
                with torch.no_grad():
                    logits, _ = local(obs)
                action = int(torch.multinomial(torch.softmax(logits[0], -1), 1, generator=gen))
                obs2, reward, terminated, truncated, info = env.step(action)
                steps += 1
                ep_return += reward
                truncated = truncated or (steps >= cfg.max_steps and not terminated)
                buf_obs.append(obs)
                buf_act.append(action)
                buf_rew.append(float(reward))
                row = {"kind": "step", "rank": rank, "episode": episode_offset + ep, "t": steps,
                       "action": action, "speed": info.get("speed"), "reward": float(reward),
                       "branch": info.get("branch"), "m_i": info.get("m_i"),
                       "m_o": info.get("m_o"), "share": info.get("share"),
                       "red_fraction": info.get("red_fraction")}
                state = f"{json.dumps(info.get('context'), sort_keys=True)}|{info.get('speed')}"
                if state not in seen:
                    seen.add(state)
                    new_states.append(state)
                obs = obs2
                if len(buf_rew) >= cfg.n_steps or terminated or truncated:
                    if terminated:
                        bootstrap = 0.0
                    else:
                        with torch.no_grad():
                            bootstrap = float(local(obs)[1][0])
                    logits_b, values_b = local(torch.as_tensor(np.stack(buf_obs)))
                    losses = a3c_losses(logits_b, values_b, torch.tensor(buf_act), buf_rew,
                                        bootstrap, cfg.gamma, cfg.entropy_coef, cfg.value_coef)
                    local.zero_grad()
                    losses.total.backward()
                    torch.nn.utils.clip_grad_norm_(local.parameters(), cfg.max_grad_norm)
                    with lock:
                        transfer_gradients(local, shared)
                        optimizer.step()
                        shared.zero_grad(set_to_none=True)
                    local.load_state_dict(shared.state_dict())
                    updates += 1
                    vals = [float(losses.policy.detach()), float(losses.value.detach()), float(losses.total.detach())]
                    loss_sums += vals
                    row.update(update=1, loss_policy=vals[0], loss_value=vals[1],
                               loss_total=vals[2], entropy=float(losses.entropy.detach()))
                    buf_obs, buf_act, buf_rew = [], [], []
                if cfg.log_every_step:
                    log_q.put(row)
                if terminated or truncated:
                    break
            mean = loss_sums / max(1, updates)
            ctx = info.get("context", {})
            with lock:
                done_counter[rank] += 1
            log_q.put({"kind": "episode", "rank": rank, "episode": episode_offset + ep,
                       "steps": steps, "return": ep_return, "success": bool(terminated),
                       "start_speed": start_speed, "final_speed": info.get("speed"),
                       "material": ctx.get("material"), "psd": json.dumps(ctx.get("psd")),
                       "loss_policy": mean[0], "loss_value": mean[1], "loss_total": mean[2],
                       "updates": updates, "wall_s": time.perf_counter() - t0,
                       "states": new_states})
    except BaseException:  # report, then die with a nonzero code so the parent replaces us
        try:
            log_q.put({"kind": "error", "rank": rank, "traceback": traceback.format_exc()})
        finally:
            os._exit(1)


class A3CTrainer:
    """Runs A3C into ``run_dir``: config.json, steps.csv, episodes.csv, events.jsonl,
    checkpoint.pt (atomic), model.pt (final weights, state_dict) and summary.json."""

    def __init__(self, config: A3CConfig, env_factory: Callable, run_dir: str | os.PathLike,
                 n_obs: int = 6, n_actions: int = 5) -> None:
        self.config = config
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

    def _progress(self, done, global_steps, global_episodes, states, deaths, run_name,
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
        n = cfg.processes
        done = [0] * n
        global_steps = global_episodes = deaths_before = 0
        states: set[str] = set()
        run_name = cfg.run_name or f"a3c_seed{cfg.seed}_{time.strftime('%Y%m%d-%H%M%S')}"
        pr = self._restore(resume)
        if pr is not None:
            done = list(pr["episodes_done"])
            global_steps, global_episodes = pr["global_steps"], pr["global_episodes"]
            states = set(pr["states"])
            deaths_before = pr.get("deaths", 0)
            run_name = pr.get("run_name", run_name)
        write_json(self.run_dir / "config.json",
                   {"run_name": run_name, "a3c": cfg.to_dict(), "resumed": bool(resume and done != [0] * n),
                    "env_factory": repr(self.env_factory)})
        ctx = mp.get_context(cfg.start_method)
        lock = ctx.Lock()
        # One log queue per worker process: a process that dies while its queue's feeder thread
        # holds the queue's write lock leaves that lock held for good, and on a shared queue every
        # other worker would then block on its next put (and at exit) for ever.
        queues: dict[int, object] = {}
        counter = torch.tensor(done, dtype=torch.int64).share_memory_()
        # checkpoint pauses: gate[0] is the pause asked for, gate[1] the last one lifted
        gate = torch.zeros(2, dtype=torch.int64).share_memory_()
        logs = {name: CsvLog(self.run_dir / name, cols) for name, cols in LOGS.items()}
        steps_log, ep_log = logs["steps.csv"], logs["episodes.csv"]
        events = open(self.run_dir / "events.jsonl", "a", encoding="utf-8")
        restarts = [0] * n
        deaths: list[dict] = []
        errors: dict[int, str] = {}
        procs: dict[int, mp.Process] = {}
        parked: set[int] = set()
        t_start = time.perf_counter()

        def start(rank: int) -> None:
            remaining = cfg.episodes_per_process - int(counter[rank])
            if remaining <= 0:
                return
            queues[rank] = ctx.Queue()
            p = ctx.Process(target=_worker, name=f"a3c-worker-{rank}",
                            args=(rank, restarts[rank], remaining, int(counter[rank]), cfg,
                                  self.env_factory, self.model, self.optimizer, lock,
                                  queues[rank], counter, gate))
            p.start()
            procs[rank] = p

        def retire(rank: int) -> None:
            # the worker has exited and its rows are drained: its queue goes with it
            q = queues.pop(rank, None)
            if q is not None:
                q.close()

        def event(kind: str, **kw) -> None:
            events.write(json.dumps({"event": kind, "time": time.time(), **kw}) + "\n")
            events.flush()

        def drain(timeout: float) -> int:
            # every row waiting in the workers' queues; waits up to ``timeout`` for the first
            deadline = time.perf_counter() + timeout
            while True:
                got = 0
                for q in list(queues.values()):
                    while True:
                        try:
                            row = q.get_nowait()
                        except queue_mod.Empty:
                            break
                        got += 1
                        handle(row)
                if got or time.perf_counter() >= deadline:
                    return got
                time.sleep(0.005)

        def handle(row: dict) -> None:
            nonlocal global_steps, global_episodes
            kind = row.pop("kind")
            if kind == "step":
                global_steps += 1
                row["global_step"] = global_steps
                steps_log.write(row)
            elif kind == "episode":
                global_episodes += 1
                states.update(row.pop("states", []))
                row["global_episode"] = global_episodes
                ep_log.write(row)
                since_ck[0] += 1
            elif kind == "parked":
                if row["gen"] == int(gate[0]):
                    parked.add(row["rank"])
            elif kind == "error":
                errors[row["rank"]] = row["traceback"]

        def checkpoint() -> None:
            with lock:
                self._checkpoint(counter, global_steps, global_episodes, states,
                                 deaths_before + len(deaths), run_name,
                                 {name: log.sync() for name, log in logs.items()})

        since_ck = [0]
        event("start", run_name=run_name, episodes_done=done)
        try:
            for r in range(n):
                start(r)
            while procs:
                drain(0.05)
                for rank, p in list(procs.items()):
                    if p.is_alive():
                        continue
                    p.join()
                    drain(0.0)
                    retire(rank)
                    del procs[rank]
                    parked.discard(rank)
                    if p.exitcode == 0 and int(counter[rank]) >= cfg.episodes_per_process:
                        continue
                    info = {"rank": rank, "exitcode": p.exitcode, "episodes_done": int(counter[rank]),
                            "restart": restarts[rank], "traceback": errors.pop(rank, None)}
                    deaths.append(info)
                    event("worker_died", **info)
                    if not lock.acquire(timeout=cfg.lock_timeout_s):
                        # no legitimate update holds the lock this long: the dead worker did
                        lock.release()
                        event("lock_released", rank=rank)
                    else:
                        lock.release()
                    if restarts[rank] >= cfg.max_restarts:
                        raise RuntimeError(f"A3C worker {rank} died {restarts[rank] + 1} times "
                                           f"(A3CConfig.max_restarts = {cfg.max_restarts}); "
                                           f"last exit code {p.exitcode}: {info['traceback']}")
                    restarts[rank] += 1
                    start(rank)
                    event("worker_replaced", rank=rank, restart=restarts[rank])
                if int(gate[0]) > int(gate[1]):
                    # pausing: checkpoint once every live worker is parked between episodes
                    if set(procs) <= parked:
                        checkpoint()
                        since_ck[0] = 0
                        parked.clear()
                        gate[1] = gate[0]
                elif since_ck[0] >= cfg.checkpoint_every and procs:
                    gate[0] += 1
            drain(0.0)
            checkpoint()
        finally:
            gate[1] = gate[0]
            for p in procs.values():
                p.terminate()
                p.join()
            for q in queues.values():
                q.close()
            for log in logs.values():
                log.close()
        with atomic_path(self.run_dir / "model.pt") as tmp:
            torch.save(self.model.state_dict(), tmp)
        summary = {"run_name": run_name, "episodes": global_episodes, "env_steps": global_steps,
                   "optimizer_steps": self.optimizer.steps, "distinct_states": len(states),
                   "wall_s_this_session": time.perf_counter() - t_start,
                   "worker_deaths": deaths_before + len(deaths), "deaths_this_session": deaths,
                   "episodes_done": [int(v) for v in counter]}
        event("end", **{k: v for k, v in summary.items() if k != "deaths_this_session"})
        events.close()
        write_json(self.run_dir / "summary.json", summary)
        return summary

    def _checkpoint(self, counter, global_steps, global_episodes, states, deaths, run_name,
                    log_bytes) -> None:
        save_checkpoint(self.checkpoint_path, self.model, self.optimizer,
                        self._progress(counter.tolist(), global_steps, global_episodes, states,
                                       deaths, run_name, log_bytes))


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
                         f"hidden={hidden}, n_actions={n_actions}): {type(exc).__name__}: {exc}") from exc
    return model
