"""One A3C worker process (pytorch-a3c's ``train.py``): its episodes, rollouts and updates.

:func:`run_worker` is the process target :class:`afrlift.control.a3c.A3CTrainer` starts. Rank
k seeds with ``seed + k`` (a replacement adds ``processes * restart``), sets
``torch.set_num_threads(1)`` (one DEM thread per environment), builds its own environment from
the picklable ``env_factory`` and runs its budget of episodes: sync the local model from the
shared one, roll out up to ``n_steps`` steps, compute the losses
(:mod:`afrlift.control.rollout`), clip the local gradients, copy them explicitly onto the shared
parameters and step the shared optimizer, both under one lock. Every step and episode goes to
the parent as a row on the worker's own queue.
"""
from __future__ import annotations

import json
import os
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import torch

from afrlift._parent_watch import watch_parent
from afrlift.control.a3c_config import A3CConfig, scheduled_lr
from afrlift.control.net import ActorCritic
from afrlift.control.rollout import a3c_losses
from afrlift.control.shared_adam import SharedAdam


def transfer_gradients(local: torch.nn.Module, shared: torch.nn.Module) -> None:
    """Copy the local model's gradients onto the shared model's parameters (new tensors each
    time, zeros where a local gradient is missing)."""
    for lp, sp in zip(local.parameters(), shared.parameters()):
        sp.grad = lp.grad.detach().clone() if lp.grad is not None else torch.zeros_like(sp)


def _wait_at_gate(rank: int, gate, log_q) -> None:
    """Between two episodes: if the parent asked for a pause (``gate[0]`` > ``gate[1]``), report
    "parked" (after every row sent so far, the queue being FIFO) and wait until it is lifted."""
    want = int(gate[0])
    if want > int(gate[1]):
        log_q.put({"kind": "parked", "rank": rank, "gen": want})
        while int(gate[1]) < want:
            time.sleep(0.005)


@dataclass
class _Worker:
    """What one worker holds: its rank, config, the shared model, optimizer and lock, its log
    queue, its local model and sampler, and the states it has seen."""

    rank: int
    cfg: A3CConfig
    shared: ActorCritic
    optimizer: SharedAdam
    lock: Any
    log_q: Any
    local: ActorCritic
    gen: torch.Generator
    seen: set = field(default_factory=set)

    def update(self, buf_obs: list, buf_act: list, buf_rew: list, obs, terminated: bool,
               episode: int = 0):
        """One A3C update from the rollout buffer, in this rank's ``episode`` (which sets the
        scheduled learning rate); returns (policy, value, total) losses and the entropy."""
        cfg, local = self.cfg, self.local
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
        lr = scheduled_lr(cfg.lr, cfg.lr_schedule, episode, cfg.episodes_per_process)
        with self.lock:
            transfer_gradients(local, self.shared)
            for group in self.optimizer.param_groups:   # this process's view of the groups
                group["lr"] = lr
            self.optimizer.step()
            self.shared.zero_grad(set_to_none=True)
        local.load_state_dict(self.shared.state_dict())
        vals = [float(losses.policy.detach()), float(losses.value.detach()), float(losses.total.detach())]
        return vals, float(losses.entropy.detach())

    def step_row(self, episode: int, t: int, action: int, reward: float, info: dict) -> dict:
        return {"kind": "step", "rank": self.rank, "episode": episode, "t": t,
                "action": action, "speed": info.get("speed"), "reward": float(reward),
                "branch": info.get("branch"), "m_i": info.get("m_i"),
                "m_o": info.get("m_o"), "share": info.get("share"),
                "red_fraction": info.get("red_fraction")}

    def note_state(self, info: dict, new_states: list) -> None:
        state = f"{json.dumps(info.get('context'), sort_keys=True)}|{info.get('speed')}"
        if state not in self.seen:
            self.seen.add(state)
            new_states.append(state)

    def episode(self, env, episode: int, reset_seed) -> dict:
        """Play one episode with updates every ``n_steps`` steps; returns its episode row."""
        cfg, local = self.cfg, self.local
        new_states: list[str] = []
        t0 = time.perf_counter()
        obs, info = env.reset(seed=reset_seed)
        start_speed = float(info.get("speed", float("nan")))
        local.load_state_dict(self.shared.state_dict())
        buf_obs, buf_act, buf_rew = [], [], []
        ep_return, steps, updates = 0.0, 0, 0
        loss_sums = np.zeros(3)
        terminated = truncated = False
        while True:
            with torch.no_grad():
                logits, _ = local(obs)
            action = int(torch.multinomial(torch.softmax(logits[0], -1), 1, generator=self.gen))
            obs2, reward, terminated, truncated, info = env.step(action)
            steps += 1
            ep_return += reward
            truncated = truncated or (steps >= cfg.max_steps and not terminated)
            buf_obs.append(obs)
            buf_act.append(action)
            buf_rew.append(float(reward))
            row = self.step_row(episode, steps, action, reward, info)
            self.note_state(info, new_states)
            obs = obs2
            if len(buf_rew) >= cfg.n_steps or terminated or truncated:
                vals, entropy = self.update(buf_obs, buf_act, buf_rew, obs, terminated, episode)
                updates += 1
                loss_sums += vals
                row.update(update=1, loss_policy=vals[0], loss_value=vals[1],
                           loss_total=vals[2], entropy=entropy)
                buf_obs, buf_act, buf_rew = [], [], []
            if cfg.log_every_step:
                self.log_q.put(row)
            if terminated or truncated:
                break
        mean = loss_sums / max(1, updates)
        ctx = info.get("context", {})
        return {"kind": "episode", "rank": self.rank, "episode": episode,
                "steps": steps, "return": ep_return, "success": bool(terminated),
                "start_speed": start_speed, "final_speed": info.get("speed"),
                "material": ctx.get("material"), "psd": json.dumps(ctx.get("psd")),
                "loss_policy": mean[0], "loss_value": mean[1], "loss_total": mean[2],
                "updates": updates, "wall_s": time.perf_counter() - t0,
                "states": new_states}


def run_worker(rank: int, restart: int, episodes: int, episode_offset: int, cfg: A3CConfig,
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
        worker = _Worker(rank, cfg, shared, optimizer, lock, log_q, local, gen)
        for ep in range(episodes):
            _wait_at_gate(rank, gate, log_q)
            row = worker.episode(env, episode_offset + ep, seed if ep == 0 else None)
            with lock:
                done_counter[rank] += 1
            log_q.put(row)
    except BaseException:  # report, then die with a nonzero code so the parent replaces us
        try:
            log_q.put({"kind": "error", "rank": rank, "traceback": traceback.format_exc()})
        finally:
            os._exit(1)
