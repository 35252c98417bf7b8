"""A3C across processes: learns a known problem, survives dead workers, resumes from checkpoints."""
import json
import time
from dataclasses import dataclass

import pytest
import torch
from control_fixtures import CrashOnceFactory, DiscMasks, TableMeasure, contexts, start_scenarios

from afrlift.control import EnvFactory
from afrlift.control.a3c import A3CConfig, A3CTrainer, load_model, transfer_gradients
from afrlift.control.checkpoint import load_checkpoint
from afrlift.control.evaluate import evaluate
from afrlift.control.logs import read_csv
from afrlift.control.net import ActorCritic

SMALL = dict(processes=2, checkpoint_every=2)
FAST = dict(SMALL, start_method="fork")  # bookkeeping tests; the default 'spawn' is used below


@dataclass(frozen=True)
class SlowFactory:
    """Env factory whose envs take ``pause_s`` per step (a stand-in for a slow simulation)."""

    base: object
    pause_s: float

    def __call__(self):
        import gymnasium as gym

        class Slow(gym.Wrapper):
            def step(inner, action):
                time.sleep(self.pause_s)
                return inner.env.step(action)
        return Slow(self.base())


def factory(**kw):
    return EnvFactory(TableMeasure(**kw), DiscMasks(), contexts())


def test_transfer_gradients_copies_local_grads_to_shared_params():
    local, shared = ActorCritic(), ActorCritic()
    logits, value = local(torch.randn(3, 6))
    (logits.sum() + value.sum()).backward()
    transfer_gradients(local, shared)
    for lp, sp in zip(local.parameters(), shared.parameters()):
        torch.testing.assert_close(sp.grad, lp.grad)
        assert sp.grad.data_ptr() != lp.grad.data_ptr()


def test_checkpoint_resume_continues_the_episode_budget(tmp_path):
    run = tmp_path / "run"
    s1 = A3CTrainer(A3CConfig(episodes_per_process=3, seed=4, **FAST), factory(), run).train()
    assert s1["episodes_done"] == [3, 3] and s1["episodes"] == 6
    ck = load_checkpoint(run / "checkpoint.pt")  # weights_only load
    assert ck["progress"]["episodes_done"] == [3, 3]
    steps1 = s1["optimizer_steps"]
    assert steps1 > 0
    trainer = A3CTrainer(A3CConfig(episodes_per_process=5, seed=4, **FAST), factory(), run)
    s2 = trainer.train(resume=True)
    assert s2["episodes_done"] == [5, 5] and s2["episodes"] == 10
    assert s2["optimizer_steps"] > steps1
    rows = read_csv(run / "episodes.csv")
    assert len(rows) == 10 and [int(r["global_episode"]) for r in rows] == list(range(1, 11))
    assert {"loss_policy", "loss_value", "loss_total", "return"} <= set(rows[0])
    steps = read_csv(run / "steps.csv")
    assert len(steps) == s2["env_steps"] and any(r["loss_total"] for r in steps)
    m = load_model(run / "model.pt")
    for a, b in zip(m.parameters(), trainer.model.parameters()):
        torch.testing.assert_close(a, b)
    assert json.loads((run / "config.json").read_text())["a3c"]["episodes_per_process"] == 5


def test_dead_worker_is_reported_and_replaced(tmp_path):
    run = tmp_path / "run"
    fac = CrashOnceFactory(factory(), str(tmp_path / "crashed"), after=3)
    s = A3CTrainer(A3CConfig(episodes_per_process=4, seed=0, **FAST), fac, run).train()
    assert s["worker_deaths"] == 1 and s["deaths_since_start"][0]["exitcode"] == 3
    assert s["episodes_done"] == [4, 4]
    events = [json.loads(line)["event"] for line in (run / "events.jsonl").read_text().splitlines()]
    assert "worker_died" in events and "worker_replaced" in events


@pytest.mark.slow
def test_a3c_learns_a_known_optimum_and_greedy_evaluation_reaches_it(tmp_path):
    # Hand-built outcome table (a test fixture, not a simulation): success band 0.85-1.15 m/s
    # for "wood" and 1.35-1.65 m/s for "paper"; worse on both sides of it.
    # One worker process: the run is then bit-reproducible (two Hogwild workers interleave their
    # updates differently on every run, so a learning assertion on them is a coin toss; their
    # reliability over seeds is measured by tools/a3c_seed_reliability.py instead). Clipping at
    # 1.0 learnt this table from all 12 seeds tried on one worker (the default 5.0: 10 of 12), so
    # the assertion does not hang on one seed's luck should another CPU round differently.
    fac = factory(above=0.8)
    cfg = A3CConfig(processes=1, episodes_per_process=2000, seed=2, lr=1e-3, max_grad_norm=1.0,
                    checkpoint_every=50)
    trainer = A3CTrainer(cfg, fac, tmp_path / "run")
    trainer.train(resume=False)
    traces = evaluate(trainer.model, fac(), start_scenarios())
    failed = [(t.scenario.name, t.speeds) for t in traces if not t.success]
    assert not failed, failed
    for t in traces:
        lo = 0.85 if t.scenario.context.material == "wood" else 1.35
        assert lo - 1e-9 <= t.final_speed <= lo + 0.3 + 1e-9


def test_one_worker_training_is_reproducible(tmp_path):
    cfg = A3CConfig(episodes_per_process=6, seed=5, **dict(FAST, processes=1))
    a = A3CTrainer(cfg, factory(), tmp_path / "a")
    b = A3CTrainer(cfg, factory(), tmp_path / "b")
    sa, sb = a.train(resume=False), b.train(resume=False)
    assert sa["optimizer_steps"] == sb["optimizer_steps"] > 0
    assert sa["env_steps"] == sb["env_steps"]
    for pa, pb in zip(a.model.parameters(), b.model.parameters()):
        assert torch.equal(pa, pb)


def test_bad_config_names_the_key():
    with pytest.raises(ValueError, match="processes = 0"):
        A3CConfig(processes=0)
    with pytest.raises(ValueError, match="start_method"):
        A3CConfig(start_method="threads")
    with pytest.raises(ValueError, match="gamma"):
        A3CConfig(gamma=1.5)


def test_progress_bar_and_tensorboard_scalars_show_each_episode_without_changing_training(tmp_path, capfd):
    pytest.importorskip("tensorboard")
    from afrlift.control.a3c import RECENT_EPISODES
    from afrlift.scalar_log import read_scalars
    base = dict(episodes_per_process=25, seed=5, **dict(FAST, processes=1))
    plain = A3CTrainer(A3CConfig(**base), factory(), tmp_path / "plain")
    plain.train(resume=False)
    capfd.readouterr()
    shown = A3CTrainer(A3CConfig(**base, tensorboard=True), factory(), tmp_path / "shown", progress=True)
    shown.train(resume=False)
    err = capfd.readouterr().err
    assert "a3c" in err and "25/25" in err and "success=" in err and "ret=" in err
    for pa, pb in zip(plain.model.parameters(), shown.model.parameters()):
        assert torch.equal(pa, pb)                 # showing progress changes nothing learnt
    eps = read_csv(tmp_path / "shown" / "episodes.csv")
    success = [r["success"] == "True" for r in eps]
    scalars = read_scalars(tmp_path / "shown" / "tensorboard")
    recent = scalars["a3c/success_rate_recent"]
    assert [s for s, _ in recent] == list(range(1, 26))
    for k, (_, value) in enumerate(recent):        # the mean over the last RECENT_EPISODES episodes
        window = success[max(0, k + 1 - RECENT_EPISODES):k + 1]
        assert value == pytest.approx(sum(window) / len(window))
    assert [v for _, v in scalars["a3c/episode_return"]] == pytest.approx([float(r["return"]) for r in eps])
    assert {"losses/policy", "losses/value", "losses/total", "a3c/return_recent"} <= set(scalars)


def test_linear_lr_schedule_falls_from_lr_to_zero_over_each_workers_budget():
    from afrlift.control.a3c_config import scheduled_lr
    assert scheduled_lr(1e-3, "constant", 7, 8) == 1e-3
    assert [scheduled_lr(1e-3, "linear", e, 4) for e in range(4)] == \
        pytest.approx([1e-3, 7.5e-4, 5e-4, 2.5e-4], rel=1e-12)
    with pytest.raises(ValueError, match="lr_schedule = 'cosine'"):
        A3CConfig(lr_schedule="cosine")


@pytest.mark.parametrize("schedule, episode, factor", [("constant", 3, 1.0), ("linear", 0, 1.0),
                                                        ("linear", 3, 0.25)])
def test_an_update_moves_the_weights_by_the_scheduled_lr(schedule, episode, factor):
    # Adam's first step moves each weight by lr * g / (|g| + eps): by lr itself wherever the
    # gradient is far above eps, so the largest move of the update is the rate it used.
    import threading
    import numpy as np
    from afrlift.control.a3c_worker import _Worker
    from afrlift.control.shared_adam import SharedAdam
    cfg = A3CConfig(processes=1, episodes_per_process=4, lr=1e-3, lr_schedule=schedule)
    torch.manual_seed(0)
    shared, local = ActorCritic(), ActorCritic()
    local.load_state_dict(shared.state_dict())
    before = [p.detach().clone() for p in shared.parameters()]
    worker = _Worker(0, cfg, shared, SharedAdam(shared.parameters(), lr=cfg.lr),
                     threading.Lock(), None, local, torch.Generator().manual_seed(0))
    obs = [np.full(6, 0.5, dtype=np.float32), np.full(6, 0.2, dtype=np.float32)]
    worker.update(obs, [1, 3], [1.0, -2.0], torch.as_tensor(obs[1]), True, episode)
    moved = max(float((p.detach() - b).abs().max()) for p, b in zip(shared.parameters(), before))
    assert moved == pytest.approx(1e-3 * factor, rel=1e-4)


def test_snapshots_keep_the_shared_weights_every_so_many_episodes_and_at_the_end(tmp_path):
    from afrlift.control.selection import snapshot_episode, snapshot_paths
    run = tmp_path / "run"
    # episodes of 6 steps at 30 ms a step, so the parent asks for the pause of a snapshot well
    # before the workers have finished their budget, however loaded the machine
    trainer = A3CTrainer(A3CConfig(episodes_per_process=3, seed=4, snapshot_every=2, max_steps=6,
                                   **FAST), SlowFactory(factory(), 0.03), run)
    trainer.train()
    paths = snapshot_paths(run)
    episodes = [snapshot_episode(p) for p in paths]
    assert episodes[-1] == 6 and len(episodes) >= 2 and episodes == sorted(set(episodes))
    assert all(b // 2 > a // 2 for a, b in zip(episodes, episodes[1:]))   # one per interval at most
    final = torch.load(paths[-1], weights_only=True)
    for k, v in trainer.model.state_dict().items():
        assert torch.equal(final[k], v)
    A3CTrainer(A3CConfig(episodes_per_process=2, seed=4, **FAST), factory(), tmp_path / "none").train()
    assert snapshot_paths(tmp_path / "none") == []
