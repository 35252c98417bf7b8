"""``kill -9`` of a run in the middle of the fill, the segmenter training and A3C: no process of
the killed run is left, the rerun finishes, and nothing is lost or done twice.

Each test starts the real code in a separate process, kills it at a point read from its
progress files, waits (bounded) for every process it had started to end, and reruns."""
from __future__ import annotations

import json

import pytest
import torch
from procs import kill_hard, running, start_python, wait_for

import kill_fixtures
from afrlift.control.checkpoint import load_checkpoint as load_a3c_checkpoint
from afrlift.control.logs import read_csv
from afrlift.elevator import MeasurementRequest, OutcomeStore

SPEEDS = [0.8, 1.0, 1.2, 1.4]


def _lines(path, word):
    return [ln.split() for ln in path.read_text().splitlines() if ln.startswith(word)] \
        if path.exists() else []


@pytest.mark.slow
def test_fill_workers_store_the_record_in_hand_and_end_when_the_run_is_killed(tmp_path, monkeypatch):
    root, progress = tmp_path / "store", tmp_path / "progress.log"
    env = {"AFR_PROGRESS": str(progress), "AFR_SLEEP": "3"}
    run = start_python(f"import kill_fixtures; kill_fixtures.fill({str(root)!r}, {SPEEDS})", env,
                       log=tmp_path / "run.log")
    wait_for(lambda: len(_lines(progress, "start")) == 2, 120, what="both workers to start a record")
    left = kill_hard(run)
    workers = {int(w[1]) for w in _lines(progress, "start")}
    assert workers <= left
    # the workers end by themselves, each after storing the record it was measuring
    wait_for(lambda: not any(running(p) for p in left), 20, what="the killed run's processes to end")
    started = [float(w[2]) for w in _lines(progress, "start")]
    assert sorted(float(w[2]) for w in _lines(progress, "end")) == sorted(started)
    store = OutcomeStore(root)
    assert all(MeasurementRequest(speed=v) in store for v in started)
    # the rerun measures only what is missing, and every record is the one for its speed
    monkeypatch.setenv("AFR_PROGRESS", str(progress))
    monkeypatch.setenv("AFR_SLEEP", "0")
    kill_fixtures.fill(str(root), SPEEDS)
    assert sorted(float(w[2]) for w in _lines(progress, "start")) == SPEEDS
    for v in SPEEDS:
        assert store.get(MeasurementRequest(speed=v)).outlet_share == pytest.approx(v / 2)


@pytest.mark.slow
def test_a3c_rerun_after_kill_logs_every_episode_once_and_counts_agree(tmp_path):
    # checkpoints 10 episodes apart: the rows logged between two of them outgrow the log's
    # write buffer, so the file holds rows after the checkpoint that the resume must cut
    run_dir, episodes = tmp_path / "a3c", 24
    run = start_python(f"import kill_fixtures; kill_fixtures.a3c({str(run_dir)!r}, {episodes}, 0.02, "
                       f"checkpoint_every=10)", log=tmp_path / "run.log")
    ck_path, steps_csv = run_dir / "checkpoint.pt", run_dir / "steps.csv"

    def rows_after_a_checkpoint():
        # a checkpoint exists and steps.csv holds rows written after it (the resume must cut them)
        if not ck_path.exists():
            return False
        pr = load_a3c_checkpoint(ck_path)["progress"]
        return pr["global_episodes"] >= 3 and steps_csv.stat().st_size > pr["log_bytes"]["steps.csv"]
    wait_for(rows_after_a_checkpoint, 180, what="rows logged after a checkpoint")
    left = kill_hard(run)
    assert len(left) >= 2  # the two workers (and multiprocessing's resource tracker)
    wait_for(lambda: not any(running(p) for p in left), 20, what="the killed run's processes to end")
    done_at_kill = load_a3c_checkpoint(ck_path)["progress"]["episodes_done"]
    assert sum(done_at_kill) < 2 * episodes

    summary = kill_fixtures.a3c(str(run_dir), episodes, checkpoint_every=10)
    eps = read_csv(run_dir / "episodes.csv")
    steps = read_csv(steps_csv)
    pairs = sorted((int(r["rank"]), int(r["episode"])) for r in eps)
    assert pairs == [(r, e) for r in range(2) for e in range(episodes)]  # each episode once
    assert [int(r["global_episode"]) for r in eps] == list(range(1, 2 * episodes + 1))
    assert summary["episodes"] == 2 * episodes and summary["episodes_done"] == [episodes] * 2
    assert summary["optimizer_steps"] == sum(int(r["updates"]) for r in eps)
    assert summary["env_steps"] == len(steps) == sum(int(r["steps"]) for r in eps)
    per_episode: dict = {}
    for r in steps:
        per_episode.setdefault((int(r["rank"]), int(r["episode"])), []).append(int(r["t"]))
    for r in eps:
        assert per_episode[(int(r["rank"]), int(r["episode"]))] == list(range(1, int(r["steps"]) + 1))
    assert [int(r["global_step"]) for r in steps] == list(range(1, len(steps) + 1))


@pytest.mark.slow
def test_segmenter_rerun_after_kill_finishes_with_the_uninterrupted_result(tmp_path):
    out, epochs = tmp_path / "seg", 5
    run = start_python(f"import kill_fixtures; kill_fixtures.segmenter({str(out)!r}, {epochs})",
                       log=tmp_path / "run.log")

    def epochs_done():
        try:
            return len(json.loads((out / "history.json").read_text()))
        except (OSError, ValueError):
            return 0
    wait_for(lambda: epochs_done() >= 2, 300, what="two finished epochs")
    left = kill_hard(run)
    wait_for(lambda: not any(running(p) for p in left), 20, what="the killed run's processes to end")
    assert epochs_done() < epochs
    res = kill_fixtures.segmenter(str(out), epochs)
    ref = kill_fixtures.segmenter(str(tmp_path / "reference"), epochs)
    assert res.epochs_run == epochs
    for a, b in zip(res.history, ref.history):
        assert a["epoch"] == b["epoch"] and a["test_dice"] == pytest.approx(b["test_dice"], abs=1e-6)
    from afrlift.vision.checkpoint import load_checkpoint
    best = load_checkpoint(out / "best.pt")
    for k, v in load_checkpoint(tmp_path / "reference" / "best.pt")["model_state"].items():
        torch.testing.assert_close(best["model_state"][k], v)
