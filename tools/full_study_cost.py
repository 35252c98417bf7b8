"""What the article's study costs at ``scale=full``: a markdown table of CPU hours and wall time
on 2 cores, 10 cores, a Ray cluster of several nodes, and with one GPU for the segmenter.

    PYTHONPATH=python python tools/full_study_cost.py \\
        --record-cpu-s 243.7 82.7 42.6 26.9 --unet-train-cpu-s 11.07 --unet-infer-cpu-s 3.03

The work is counted from the composed plan (``+experiment=wood scale=full`` unless
``--overrides`` says otherwise): the fill stage's records (training contexts and evaluation
sweeps, as ``stage_fill`` collects them), the A3C steps (processes x episodes x max steps:
with Dirichlet contexts each step is a state the store has not seen, so a record, an upper
bound), the window frames of those records that the segmenter masks, and the segmenter's
epochs over the training and test images. The per-unit costs are measured elsewhere and
passed in: ``--record-cpu-s`` one or more CPU seconds per record including its fill settling
(``tools/bench_full_scale.py``; their mean is used), ``--unet-train-cpu-s`` and
``--unet-infer-cpu-s`` per image (``tools/bench_unet_full.py``). Parallel stages are divided
by the cores that can work at once (the fill: all of them; A3C: at most its processes; the
segmenter: one node's cores); that assumes perfect scaling, so the wall times are lower bounds.
The GPU row uses the forward pass's floating-point operations per image and an assumed
sustained rate (``--gpu-tflops``), not a measurement.
"""
from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))


def count_work(experiment: str, overrides: list[str]) -> dict:
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf
    import orchestrator.schema  # noqa: F401  (registers config_schema)
    from orchestrator.build import build_plan
    from orchestrator.stages import RunContext
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+experiment={experiment}", *overrides])
    plan = build_plan(OmegaConf.to_container(cfg, resolve=True), base_dir=ROOT)
    rc = RunContext(plan, tempfile.mkdtemp(prefix="full_study_cost."))
    states = list(rc.train_states())
    states += [(s.context, float(v)) for s in plan.scenarios for v in rc.baseline_grid(s.context)]
    fill = len({rc.measure.request(c, v).key() for c, v in states})
    a3c_steps = plan.a3c.processes * plan.a3c.episodes_per_process * plan.a3c.max_steps
    d = plan.vision["data"]
    return {"fill_records": fill, "a3c_records": a3c_steps, "a3c_processes": plan.a3c.processes,
            "frames_per_record": plan.dem.frames_per_bucket * plan.scene.buckets_measured,
            "epochs": plan.train.epochs, "train_images": d["train_images"],
            "test_images": d["test_images"], "image": (d["height"], d["width"])}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--experiment", default="wood")
    ap.add_argument("--overrides", nargs="*", default=["scale=full"])
    ap.add_argument("--record-cpu-s", type=float, nargs="+", required=True)
    ap.add_argument("--unet-train-cpu-s", type=float, required=True)
    ap.add_argument("--unet-infer-cpu-s", type=float, required=True)
    ap.add_argument("--unet-forward-gflop", type=float, default=230.3)
    ap.add_argument("--gpu-tflops", type=float, default=20.0,
                    help="assumed sustained rate of the GPU row [TFLOP/s]")
    ap.add_argument("--nodes", type=int, default=4)
    ap.add_argument("--cores-per-node", type=int, default=10)
    a = ap.parse_args(argv)
    w = count_work(a.experiment, a.overrides)
    rec = statistics.mean(a.record_cpu_s)
    h = 3600.0
    fill = w["fill_records"] * rec / h
    a3c = w["a3c_records"] * rec / h
    masks = w["a3c_records"] * w["frames_per_record"] * a.unet_infer_cpu_s / h
    seg = w["epochs"] * (w["train_images"] * a.unet_train_cpu_s + w["test_images"] * a.unet_infer_cpu_s) / h
    gpu_flop = w["epochs"] * (w["train_images"] * 3 + w["test_images"]) * a.unet_forward_gflop * 1e9
    seg_gpu = gpu_flop / (a.gpu_tflops * 1e12) / h
    masks_gpu = w["a3c_records"] * w["frames_per_record"] * a.unet_forward_gflop * 1e9 / (a.gpu_tflops * 1e12) / h
    cluster = a.nodes * a.cores_per_node

    def wall(cores_fill, cores_a3c, cores_seg, gpu=False):
        a3c_cores = min(cores_a3c, w["a3c_processes"])
        f = fill / cores_fill
        r = a3c / a3c_cores + (masks_gpu if gpu else masks / a3c_cores)
        s = seg_gpu if gpu else seg / cores_seg
        return f, r, s, f + r + s

    def fmt(hours):
        return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:.1f} d"

    rows = [("2 cores", *wall(2, 2, 2)), ("10 cores", *wall(10, 10, 10)),
            (f"Ray cluster, {a.nodes} nodes x {a.cores_per_node} cores (fill on Ray)",
             *wall(cluster, cluster, a.cores_per_node)),
            (f"10 cores + one GPU for the segmenter (assumed {a.gpu_tflops:g} TFLOP/s)",
             *wall(10, 10, 10, gpu=True))]
    print(f"Work (+experiment={a.experiment} {' '.join(a.overrides)}): {w['fill_records']} fill "
          f"records, up to {w['a3c_records']} A3C records ({w['a3c_processes']} processes) with "
          f"{w['frames_per_record']} frames each to segment, {w['epochs']} segmenter epochs of "
          f"{w['train_images']} + {w['test_images']} images at {w['image'][0]} x {w['image'][1]}; "
          f"{rec:.1f} CPU-s per record. CPU hours: fill {fill:.1f}, A3C records {a3c:.1f}, "
          f"A3C masks {masks:.1f}, segmenter {seg:.1f}; total {fill + a3c + masks + seg:.1f}.")
    print()
    print("| machine | fill | A3C (records + masks) | segmenter | total |")
    print("|---|---|---|---|---|")
    for name, f, r, s, t in rows:
        print(f"| {name} | {fmt(f)} | {fmt(r)} | {fmt(s)} | **{fmt(t)}** |")
    print("| article: LIGGGHTS + CFD, 10 cores, A3C only (220 episodes) | | 20 d | (GPU) | 20 d |")


if __name__ == "__main__":
    main()
