"""PNG of the elevator head with the plexiglass window outlined (like the article's Figure 4),
and optionally a VTK time series of the run for ParaView.

    PYTHONPATH=python python tools/elevator_snapshot.py --speed 1.0 --out snapshots/head \
        [--vtk snapshots/vtk/head]
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import numpy as np  # noqa: E402
import yaml  # noqa: E402

from afrlift.elevator import (PSD, MaterialConfig, MeasurementRequest, RunConfig,  # noqa: E402
                              SceneConfig)
from afrlift.elevator import geometry as geo  # noqa: E402
from afrlift.elevator.measure import run_measurement  # noqa: E402


def draw(record, scene: SceneConfig, out: pathlib.Path, frame_index: int) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle
    lay = geo.head_layout(scene)
    prof = geo.BucketProfile.from_scene(scene)
    path = geo.belt_path(scene)
    fig, ax = plt.subplots(figsize=(6, 6))
    # walls
    for name, (v, tri) in geo.casing_meshes(scene, 0.0, 0.1).items():
        pts = v[v[:, 1] == 0.0]
        ax.plot(pts[:, 0], pts[:, 2], "-", color="0.2", lw=2)
    th = np.linspace(0, 2 * math.pi, 200)
    ax.plot(scene.pulley_radius * np.cos(th), scene.pulley_radius * np.sin(th), color="0.5")
    f = record.frames[frame_index]
    # buckets at the frame's time
    s_entry = scene.lower_loop - scene.head_entry
    for k in range(int(path.length // scene.pitch)):
        s = s_entry - k * scene.pitch + record.speed * f.time
        p, t, n = geo.frame_at(path, s)
        x, z = geo.local_to_world(*prof.corners[[3, 0, 1, 2]].T, p[0], t[0], n[0])
        ax.plot(x, z, color="tab:blue", lw=1.5)
    w = record.window
    for fr in record.frames:
        if abs(fr.time - f.time) < 1e-9:
            for u, ww, r in zip(fr.u, fr.w, fr.radius):
                ax.add_patch(Circle((u + w.x_min, ww + w.z_min), r, color="saddlebrown", alpha=0.8))
    ax.add_patch(Rectangle((w.x_min, w.z_min), w.width, w.height, fill=False, ec="red", lw=2,
                           label="plexiglass window"))
    x0, x1, z0, z1 = w.reward_window
    ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, fill=False, ec="green", lw=1.5, ls="--",
                           label="reward window"))
    x0, x1, z0, z1 = w.fallback_region
    ax.add_patch(Rectangle((x0, z0), x1 - x0, z1 - z0, fill=True, fc="red", alpha=0.15,
                           label="fall-back region"))
    ax.set_xlim(lay.x_back - 0.05, lay.x_front + 0.05)
    ax.set_ylim(scene.fallback_level - 0.05, lay.z_roof + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (toward the chute)")
    ax.set_ylabel("z [m]")
    ax.set_title(f"{record.frames[frame_index].material}, v = {record.speed} m/s, t = {f.time:.2f} s "
                 f"(only window particles drawn)")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out.with_suffix(".png"), dpi=110)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--psd", default="uniform")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--frame", type=int, default=2)
    ap.add_argument("--out", default="snapshots/head")
    ap.add_argument("--vtk", default=None, help="prefix of a VTK time series (every 0.02 s)")
    ap.add_argument("--fills", default="fills")
    a = ap.parse_args(argv)
    conf = ROOT / "conf"
    sc = SceneConfig.from_dict(yaml.safe_load((conf / "scene/elevator.yaml").read_text()))
    req = MeasurementRequest(
        scene=sc, speed=a.speed, run=RunConfig(),
        material=MaterialConfig.from_dict(yaml.safe_load((conf / "material" / f"{a.material}.yaml").read_text())),
        psd=PSD.from_dict(yaml.safe_load((conf / "psd" / f"{a.psd}.yaml").read_text())))
    if a.vtk:
        pathlib.Path(a.vtk).parent.mkdir(parents=True, exist_ok=True)
    rec = run_measurement(req, cache_dir=a.fills, vtk_prefix=a.vtk)
    draw(rec, sc, pathlib.Path(a.out), min(a.frame, len(rec.frames) - 1))
    print(f"wrote {pathlib.Path(a.out).with_suffix('.png')}; m_o/m_i = {rec.outlet_share:.3f}")


if __name__ == "__main__":
    main()
