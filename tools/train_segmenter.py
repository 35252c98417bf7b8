#!/usr/bin/env python3
"""Train a segmenter on frames of the outcome store: the pipeline's fill, dataset and segmenter
stages of an experiment, and its report (Tables 1 and 3, Figs. 14-19).

    python tools/train_segmenter.py --out outputs/vision/unet-laptop              # laptop scale
    python tools/train_segmenter.py --out outputs/vision/tu -- vision=transunet scale=full
    python tools/train_segmenter.py --out outputs/vision/unet -- vision.train.time_limit_s=1200

Extra arguments after ``--`` are Hydra overrides of ``conf/`` (the schema checks them).
Everything is cached by content under ``paths.cache_dir``, as the orchestrator caches it.
"""
from __future__ import annotations

import argparse
import dataclasses
import pathlib

from orchestrator.compose import ROOT, compose_plan
from orchestrator.pipeline import run_stages


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--out", type=pathlib.Path, required=True, help="run folder (report, figures)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    a = ap.parse_args(argv)
    plan = compose_plan([f"+experiment={a.experiment}", *a.overrides], ROOT)
    plan = dataclasses.replace(plan, stages=("fill", "dataset", "segmenter", "report"))
    summary = run_stages(plan, a.out.resolve())
    seg = summary["stages"]["segmenter"]
    for split, scores in seg["table3"].items():
        print(f"{split:8s} dice {scores['dice']:.4f}  IoU {scores['iou']:.4f}  "
              f"precision {scores['precision']:.4f}")
    print(f"{seg['model']}: {seg['epochs_run']} epochs ({seg['stopped_because']}), "
          f"{seg['train_seconds']:.0f} s; report {a.out / 'report.html'}")


if __name__ == "__main__":
    main()
