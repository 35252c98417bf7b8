"""SHA-256 of the weights and logs of a one-process A3C run on the known problem.

One worker process makes A3C bit-reproducible, so two versions of the trainer that learn the
same thing print the same hashes (the logs' wall times left out). Both start methods are run;
they must agree with each other too::

    python tools/a3c_weights_hash.py --episodes 300
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import pathlib
import tempfile

import torch

from afrlift.control import EnvFactory
from afrlift.control.a3c import A3CConfig, A3CTrainer
from afrlift.control.known_problem import DiscMasks, TableMeasure, contexts


def state_hash(state: dict) -> str:
    h = hashlib.sha256()
    for name, tensor in state.items():
        h.update(name.encode())
        h.update(tensor.detach().cpu().numpy().tobytes())
    return h.hexdigest()


def logs_hash(run: pathlib.Path) -> str:
    h = hashlib.sha256()
    for name in ("episodes.csv", "steps.csv"):
        with open(run / name, newline="", encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                row.pop("wall_s", None)
                h.update(repr(sorted(row.items())).encode())
    return h.hexdigest()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=2)
    args = ap.parse_args()
    for method in ("fork", "spawn"):
        with tempfile.TemporaryDirectory() as d:
            run = pathlib.Path(d) / "run"
            cfg = A3CConfig(processes=1, episodes_per_process=args.episodes, seed=args.seed,
                            max_grad_norm=1.0, checkpoint_every=50, start_method=method)
            trainer = A3CTrainer(cfg, EnvFactory(TableMeasure(above=0.8), DiscMasks(), contexts()), run)
            s = trainer.train(resume=False)
            saved = torch.load(run / "model.pt", map_location="cpu", weights_only=True)
            print(f"{method}: {s['episodes']} episodes, {s['env_steps']} env steps, "
                  f"{s['optimizer_steps']} optimizer steps")
            print(f"{method}: weights sha256 {state_hash(trainer.model.state_dict())} "
                  f"(model.pt {state_hash(saved)})")
            print(f"{method}: logs sha256 {logs_hash(run)}")


if __name__ == "__main__":
    main()
