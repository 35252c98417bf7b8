"""PNG of the elevator head with the plexiglass window outlined (like the article's Figure 4),
and optionally a VTK time series of the run for ParaView.

    PYTHONPATH=python python tools/elevator_snapshot.py --speed 1.0 --out-dir snapshots [--no-vtk]

Writes ``<out-dir>/head.png`` (buckets, casing, hood, chute lip, the particles the camera sees
in the window at one discharge phase, window / reward window / fall-back region outlined) and
``<out-dir>/vtk/elevator_NNNNN_{particles,meshes}.vtp`` every 0.02 s with the collections
``<out-dir>/vtk/elevator_{particles,meshes}.pvd`` (ParaView opens a .pvd as one time series at
the simulated times).
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys


ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import numpy as np  # noqa: E402

from afrlift.elevator import SceneConfig  # noqa: E402
from afrlift.elevator import geometry as geo  # noqa: E402
from afrlift.elevator.measure import run_measurement  # noqa: E402
from afrlift.elevator.scene import entry_arc_length  # noqa: E402
from afrlift.pipeline.plan import request  # noqa: E402
from orchestrator.compose import compose_plan  # noqa: E402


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
    z_low = scene.fallback_level - 0.05
    ax.plot([lay.x_back, lay.x_back], [z_low, lay.z_roof], "-", color="0.2", lw=2)  # casing
    ax.plot([lay.x_lip, lay.x_lip], [z_low, lay.z_lip], "-", color="0.2", lw=2)  # chute lip
    ax.plot([lay.x_back, lay.x_front, lay.x_front], [lay.z_roof, lay.z_roof, z_low], "-",
            color="0.2", lw=2)  # hood roof and front wall
    th = np.linspace(0, 2 * math.pi, 200)
    ax.plot(scene.pulley_radius * np.cos(th), scene.pulley_radius * np.sin(th), color="0.5")
    f = record.frames[frame_index]
    # buckets at the frame's time
    s_entry = entry_arc_length(scene)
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
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--material", default="wood")
    ap.add_argument("--psd", default="uniform")
    ap.add_argument("--scene", default="elevator")
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--buckets", type=int, default=1)
    ap.add_argument("--frame", type=int, default=2, help="index of the window frame drawn")
    ap.add_argument("--out-dir", default="snapshots")
    ap.add_argument("--no-vtk", action="store_true", help="skip the VTK time series")
    ap.add_argument("--vtk-interval", type=float, default=0.02, help="seconds between VTK files")
    ap.add_argument("--fills", default="fills")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides of conf/ without a scale (after --)")
    a = ap.parse_args(argv)
    plan = compose_plan(["~scale", f"scene={a.scene}", f"scene.buckets_measured={a.buckets}",
                         f"psd={a.psd}", *a.overrides], ROOT)
    req = request(plan, a.material, a.speed)
    sc = req.scene
    out = pathlib.Path(a.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    vtk = None if a.no_vtk else str(out / "vtk" / "elevator")
    rec = run_measurement(req, cache_dir=a.fills, vtk_prefix=vtk, vtk_interval=a.vtk_interval)
    if not rec.frames:
        raise SystemExit("the record has no window frames to draw")
    draw(rec, sc, out / "head.png", min(a.frame, len(rec.frames) - 1))
    n_vtk = len(list((out / "vtk").glob("*_particles.vtp"))) if vtk else 0
    print(f"wrote {out / 'head.png'} and {n_vtk} VTK steps under {out / 'vtk'}; "
          f"m_o/m_i = {rec.outlet_share:.3f}")


if __name__ == "__main__":
    main()
