#!/usr/bin/env python3
"""Which camera changes cost a segmenter its shifted-set dice: the test records' frames rendered
with the training style except for one axis, or one group of axes, taken from the shifted
ranges (and the reverse: the shifted style with one group brought back to training), scored
against their ground truth. Prints one line per variant; asserts nothing.

    .venv/bin/python tools/shifted_axes.py --checkpoint <cache>/vision/segmenter/<key>/best.pt \\
        --experiment wood -- paths.cache_dir=<cache>

Extra arguments after ``--`` are Hydra overrides of ``conf/`` (the experiment's image size and
records must be the checkpoint's). The frames are the dataset stage's test records, rendered
afresh (``--images`` of them, seeded), with the training sprites unless a line says otherwise.
"""
from __future__ import annotations

import argparse
import dataclasses
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from afrlift.pipeline import dataset as dataset_stage  # noqa: E402
from afrlift.vision import Segmenter, StyleRanges  # noqa: E402
from afrlift.vision.camera import WindowCamera  # noqa: E402
from afrlift.vision.compositor import Compositor  # noqa: E402
from afrlift.vision.metrics import ScoreAccumulator  # noqa: E402
from orchestrator.compose import ROOT, compose_plan  # noqa: E402

GROUPS = {
    "blur (exposure, shake, defocus)": ("exposure_s", "shake_px", "defocus_px"),
    "noise and JPEG": ("noise_sigma", "jpeg_quality"),
    "light (gain, tint, warmth, gradient, vignetting, glare, gamma)":
        ("gain_change", "tint_spread", "warmth", "light_gradient", "vignette", "glare", "gamma_change"),
    "pose (rotation, zoom)": ("rotation_deg", "scale_change"),
    "clutter (casing families, distractors)": ("backgrounds", "distractors"),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--images", type=int, default=60, help="frames per variant")
    ap.add_argument("--single", action="store_true", help="also every axis alone")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides (after --)")
    a = ap.parse_args(argv)
    plan = compose_plan([f"+experiment={a.experiment}", "progress=false", *a.overrides], ROOT)
    inputs, config = dataset_stage.inputs_for(plan, {})
    _, test_records = dataset_stage.split(inputs.records, config)
    frames = [(f, r.window) for r in test_records for f in r.frames]
    frames = [frames[k % len(frames)] for k in range(a.images)]
    bank, shifted_bank = inputs.render.bank(), inputs.shifted.bank()
    seg = Segmenter.from_checkpoint(a.checkpoint, num_threads=1)
    training, shifted = StyleRanges.training(), StyleRanges.shifted()

    def score(style: StyleRanges, sprites) -> tuple[float, float, float]:
        comps: dict = {}
        acc = ScoreAccumulator()
        for k, (frame, geometry) in enumerate(frames):
            comp = comps.get(geometry)
            if comp is None:
                comp = comps[geometry] = Compositor(WindowCamera(geometry, config.width, config.height), sprites)
            rng = np.random.default_rng([config.seed, 5, k])
            image, mask = comp.render(frame, style.sample(rng), rng)
            acc.update(seg.predict(image), mask > 0)
        r = acc.result()
        return r.dice, r.precision, r.recall

    def take(base: StyleRanges, source: StyleRanges, axes) -> StyleRanges:
        return dataclasses.replace(base, **{ax: getattr(source, ax) for ax in axes})

    corner = {f.name: (getattr(training, f.name)[1],) * 2 for f in dataclasses.fields(training)
              if f.name != "backgrounds"}
    corner["jpeg_quality"] = (training.jpeg_quality[0],) * 2   # lower quality is the harsher end
    rows = [("training style", training, bank), ("shifted style and sprites", shifted, shifted_bank),
            ("training style, shifted sprites", training, shifted_bank),
            ("every training axis at its harsh end", dataclasses.replace(training, **corner), bank)]
    rows += [(f"training + shifted {g}", take(training, shifted, axes), bank) for g, axes in GROUPS.items()]
    rows += [(f"shifted but training {g}", take(shifted, training, axes), bank) for g, axes in GROUPS.items()]
    if a.single:
        rows += [(f"training + shifted {f.name}", take(training, shifted, (f.name,)), bank)
                 for f in dataclasses.fields(training)]
    print(f"{a.images} frames of {len(test_records)} test records at {config.width} x {config.height}")
    for label, style, sprites in rows:
        d, p, r = score(style, sprites)
        print(f"{label:80s} dice {d:.3f}  precision {p:.3f}  recall {r:.3f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
