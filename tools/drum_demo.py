"""Particles poured into a rotating drum (a closed triangle-mesh cylinder), written as VTK.

    python tools/drum_demo.py --out outputs/drum --seconds 1.0

Writes ``<out>/drum_NNNNN_{particles,meshes}.vtp`` and ``<out>/drum_{particles,meshes}.pvd``
(open the .pvd in ParaView: a time series at the simulated times).

Prints the kinetic energy as it goes and the dynamic angle of repose of the bed at the end.
"""
from __future__ import annotations

import argparse
import pathlib

import numpy as np
from tqdm import tqdm

from afrlift.dem import Material, Rotation, Simulation, VtkSeries


def drum_mesh(radius: float, width: float, segments: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """A closed cylinder about the y axis: (V, 3) vertices and (T, 3) triangles."""
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(ang), np.zeros_like(ang), radius * np.sin(ang)], axis=1)
    front, back = ring + [0, -width / 2, 0], ring + [0, width / 2, 0]
    centres = np.array([[0, -width / 2, 0], [0, width / 2, 0]])
    vertices = np.vstack([front, back, centres])
    tris = []
    for k in range(segments):
        a, b = k, (k + 1) % segments
        tris += [[a, b, segments + b], [a, segments + b, segments + a]]
        tris += [[2 * segments, b, a], [2 * segments + 1, segments + a, segments + b]]
    return vertices, np.array(tris)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="outputs/drum")
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--omega", type=float, default=3.0, help="drum speed [rad/s]")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    R, W = 0.15, 0.06
    with Simulation(dt=2e-5, domain=((-0.2, -0.05, -0.2), (0.2, 0.05, 0.2)),
                    threads=args.threads) as sim:
        wood = sim.add_material(Material(young=5e6, poisson=0.3, density=700, restitution=0.4,
                                         friction=0.5, rolling_friction=0.05))
        v, t = drum_mesh(R, W)
        sim.add_mesh(v, t, wood, motion=Rotation((0, 0, 0), (0, 1, 0), args.omega))
        n = sim.insert_box((-0.09, -0.025, -0.09), (0.09, 0.025, 0.09), [0.01, 0.005], [0.5, 0.5],
                           wood, mass=0.6, seed=1)
        print(f"inserted {n} particles")
        steps = int(args.seconds / sim.dt)
        per_frame = max(1, steps // args.frames)
        series = VtkSeries(out / "drum")
        for frame in tqdm(range(args.frames), desc="drum"):
            sim.step(per_frame)
            series.write(sim)
        a = sim.extract_atoms()
        x, z = a["x"][:, 0], a["x"][:, 2]
        slope = np.polyfit(x[z > np.percentile(z, 80)], z[z > np.percentile(z, 80)], 1)[0]
        print(f"t = {sim.time:.2f} s, kinetic energy {sim.extract_variable('ke'):.3g} J, "
              f"bed surface slope {np.degrees(np.arctan(abs(slope))):.1f} deg; VTK in {out}/")


if __name__ == "__main__":
    main()
