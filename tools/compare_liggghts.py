"""Side by side with LIGGGHTS: the same case in our DEM core and in Debian's `liggghts`.

    PYTHONPATH=python python tools/compare_liggghts.py --quick            # a fast check
    PYTHONPATH=python python tools/compare_liggghts.py                    # the recorded figures
    PYTHONPATH=python python tools/compare_liggghts.py --cases box --box-n 50000

One line per case: case, physics figure in our core and in LIGGGHTS, particle-steps per second
in each (one thread: our core with threads=1, LIGGGHTS serial), ratio ours / LIGGGHTS.

Cases (the contact law is Hertz + tangential history in both, LIGGGHTS' mixing of Y*, G* and
damping from e; rolling friction is cdt on the full relative rotation, `torsionTorque on`):
  restitution  two spheres head-on, e = 0.2, 0.5, 0.9: measured e in each code.
  box          spheres of radius 5 mm settling in an open box from the same lattice state
               (positions and velocities written to a LIGGGHTS data file); a warm-up, then
               `--repeats` timed segments of the same number of steps, median rate; figures:
               mean height and kinetic energy at the end.
  heap         a heap poured in identical batches onto a square plate with a rim (the same STL
               mesh in both), mu_r = 0 and 0.3; figure: the angle of a straight-line fit of the
               surface profile (highest sphere top per radial bin), the same code for both.
  spin_down    two equal spheres at their SJKR equilibrium overlap, one spinning at 2 rad/s
               across the normal, tangential_reduce off and on; figure: its spin after 0.02 s.
  wall_impact  a sphere hits a plane at 1 m/s, 25 deg from the normal; figure: its spin after.
  lift         a column of spheres (the same data file) settles in an open tube (the same STL)
               on a plane; the tube is lifted at 0.25 m/s and the column collapses into a heap:
               mu_r 0.1 and 0.3, cdt and epsd2; figure: the heap's angle (radial profile fit).
  drum         spheres (the same data file) in a closed 960-triangle drum (the same STL),
               r 0.15 m x 0.10 m, turning about y at 2 pi / 3 rad/s; warm-up, then timed
               segments; figure: the angle of the bed's centre of mass from below the axis.

Everything is seeded; files go under --workdir (default: a new temporary folder); the LIGGGHTS
command of each run is printed. Timings on a shared machine are noisy: the load (`uptime`)
is printed with the results.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import pathlib
import re
import resource
import string
import subprocess
import sys
import tempfile
import time
from typing import Callable, Optional

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # numpy's BLAS threads would share the cores
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "tools"))  # dem_cases, the cases the DEM tools share

from afrlift.dem import Material, Rotation, Simulation, Translation  # noqa: E402
from dem_cases import BOX_LAYERS, BOX_RADIUS, BOX_SPACING, box_state  # noqa: E402,F401

TEMPLATES = ROOT / "tools" / "liggghts"
GRAVITY = 9.81


# ---- settings ------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Mat:
    """One material, the same in both codes (the comparison's wood-like spheres)."""
    young: float = 5e6
    poisson: float = 0.3
    density: float = 700.0
    restitution: float = 0.4
    friction: float = 0.5
    rolling_friction: float = 0.0
    rolling_model: str = "cdt"       # or "epsd2"
    cohesion: float = 0.0            # SJKR cohesion energy density [J/m^3]
    tangential_reduce: bool = False  # LIGGGHTS' `tangential_reduce` of sjkr

    def ours(self) -> Material:
        return Material(young=self.young, poisson=self.poisson, density=self.density,
                        restitution=self.restitution, friction=self.friction,
                        rolling_friction=self.rolling_friction, rolling_model=self.rolling_model,
                        cohesion=self.cohesion)

    def liggghts_models(self) -> tuple[str, str, str]:
        """(model names after `tangential history`, their keywords, the property fixes)."""
        models, keywords, props = [], [], []
        if self.cohesion > 0:
            models.append("cohesion sjkr")
            keywords.append(f"tangential_reduce {'on' if self.tangential_reduce else 'off'}")
            props.append(f"fix m6 all property/global cohesionEnergyDensity peratomtypepair 1 "
                         f"{self.cohesion!r}")
        if self.rolling_friction > 0:
            models.append(f"rolling_friction {self.rolling_model}")
            keywords.append("torsionTorque on")  # our rolling acts on the full w_i - w_j
            props.append(f"fix m5 all property/global coefficientRollingFriction "
                         f"peratomtypepair 1 {self.rolling_friction!r}")
        return " ".join(models), " ".join(keywords), "\n".join(props)


@dataclasses.dataclass
class Result:
    case: str
    figure: str          # what the figure is
    ours: float
    lig: float
    pss_ours: float      # particle-steps per second
    pss_lig: float
    note: str = ""
    cpu_ours: float = float("nan")  # particle-steps per CPU second over the whole run
    cpu_lig: float = float("nan")

    def line(self) -> str:
        ratio = self.pss_ours / self.pss_lig if self.pss_lig > 0 else float("nan")
        cpu = self.cpu_ours / self.cpu_lig if self.cpu_lig > 0 else float("nan")
        return (f"{self.case:<22} {self.figure:<14} {self.ours:>11.5g} {self.lig:>11.5g} "
                f"{self.pss_ours:>11.3g} {self.pss_lig:>11.3g} {ratio:>7.2f} {cpu:>7.2f}  {self.note}")


HEADER = (f"{'case':<22} {'figure':<14} {'ours':>11} {'LIGGGHTS':>11} {'ps/s ours':>11} "
          f"{'ps/s LIG':>11} {'ratio':>7} {'cpu':>7}")
# ratio: ours / LIGGGHTS of the wall-clock rates (median of the timed segments where there are
# several); cpu: the same ratio from CPU seconds of the whole run (the start-up included), which
# a busy shared machine disturbs less.


# ---- LIGGGHTS scripts ------------------------------------------------------------------------
class _Slots(string.Template):
    delimiter = "@"  # LIGGGHTS keeps ${name} for its own variables


def render(name: str, **slots) -> str:
    return _Slots((TEMPLATES / name).read_text()).substitute(
        {k: (repr(float(v)) if isinstance(v, float) else str(v)) for k, v in slots.items()})


def script(case_file: str, mat: Mat, dt: float, skin: float, make_box: str, **slots) -> str:
    models, keywords, props = mat.liggghts_models()
    head = render("header.in", make_box=make_box, skin=skin, young=mat.young,
                  poisson=mat.poisson, restitution=mat.restitution, friction=mat.friction,
                  properties=props, models=models, keywords=keywords, dt=dt)
    # fix wall/gran takes the model names before `mesh ...` and their keywords after it
    body = render(case_file, models=models, keywords=keywords, **slots)
    return head + "\n" + body


def region_box(lo, hi) -> str:
    lo, hi = [float(c) for c in lo], [float(c) for c in hi]
    return (f"region          domain block {lo[0]!r} {hi[0]!r} {lo[1]!r} {hi[1]!r} {lo[2]!r} "
            f"{hi[2]!r} units box\ncreate_box      1 domain")


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")


@dataclasses.dataclass
class LigRun:
    stdout: str
    loops: list  # (seconds, steps, atoms) of each `run`
    cpu: float = float("nan")  # user + system seconds of the liggghts process

    def result(self) -> str:
        lines = [l for l in self.stdout.splitlines() if l.startswith("RESULT")]
        if not lines:
            raise RuntimeError("LIGGGHTS printed no RESULT line; its output ends:\n" + self.stdout[-3000:])
        return lines[-1]


def run_liggghts(text: str, workdir: pathlib.Path, name: str, timeout: float) -> LigRun:
    path = workdir / f"{name}.in"
    path.write_text(text)
    cmd = ["liggghts", "-in", path.name, "-log", f"{name}.log", "-nocite"]
    print(f"  $ (cd {workdir} && OMP_NUM_THREADS=1 {' '.join(cmd)})", flush=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, errors="replace",
                       timeout=timeout, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    (workdir / f"{name}.screen").write_text(p.stdout + p.stderr)
    if p.returncode != 0 or "ERROR" in p.stdout:
        err = [l for l in (p.stdout + p.stderr).splitlines() if "ERROR" in l]
        raise RuntimeError(f"liggghts failed on {path} (rc {p.returncode}): "
                           f"{err[:3] or (p.stdout + p.stderr)[-2000:]}")
    loops = [(float(a), int(b), int(c)) for a, b, c in _LOOP.findall(p.stdout)]
    return LigRun(p.stdout, loops, cpu)


def median_rate(rates) -> float:
    return float(np.median(rates)) if len(rates) else float("nan")


def load() -> str:
    return open("/proc/loadavg").read().split()[0]


# ---- case a: two-sphere restitution ------------------------------------------------------------
def case_restitution(e: float, workdir: pathlib.Path, a) -> Result:
    mat = Mat(restitution=e)
    r, v_rel, dt, steps = 0.005, 1.0, 1e-6, 5000
    x1, x2 = -r - 0.001, r + 0.001
    v1, v2 = 0.5 * v_rel, -0.5 * v_rel
    lo, hi = (-0.05,) * 3, (0.05,) * 3
    # ours
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r) as sim:
        t = sim.add_material(mat.ours())
        sim.add_particles([[x1, 0, 0], [x2, 0, 0]], radius=r, material=t,
                          v=[[v1, 0, 0], [v2, 0, 0]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        order = np.argsort(at["id"])
        vx = at["v"][order, 0]
        e_ours = -(vx[1] - vx[0]) / (v2 - v1)
    pss_ours = 2 * steps / el
    # LIGGGHTS
    text = script("restitution.in", mat, dt, 0.5 * r, region_box(lo, hi), x1=x1, x2=x2,
                  diameter=2 * r, density=mat.density, v1=v1, v2=v2, v_rel=v_rel, steps=steps,
                  e_set=e)
    run = run_liggghts(text, workdir, f"restitution_e{e}", a.timeout)
    e_lig = float(run.result().split()[-1])
    sec, n, atoms = run.loops[-1]
    return Result(f"restitution e={e}", "e measured", e_ours, e_lig, pss_ours, atoms * n / sec,
                  f"|ours-LIG|/e = {abs(e_ours - e_lig) / e:.2e}, ours-set {e_ours - e:+.2e}; "
                  f"2 spheres: the rates are per-step overhead")


# ---- cohesive spin-down -------------------------------------------------------------------------
def cohesive_equilibrium_overlap(mat: Mat, r1: float, r2: float) -> float:
    """Overlap at which the Hertz force of two spheres equals their SJKR cohesion k_c A
    (bisection, as dem_core/tests/check.h)."""
    y_eff = mat.young / (2.0 * (1.0 - mat.poisson ** 2))
    r_eff = r1 * r2 / (r1 + r2)

    def net(o):
        d = r1 + r2 - o
        area = -math.pi / 4 * (d - r1 - r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2) / (d * d)
        return 4.0 / 3.0 * y_eff * math.sqrt(r_eff * o) * o - mat.cohesion * area

    lo, hi = 1e-15, 0.5 * min(r1, r2)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if net(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


SPIN_DOWN = dict(r=0.005, w0=2.0, dt=1e-6, steps=20000)  # dem_core/tests/test_cohesion.cpp


def case_spin_down(reduce: bool, workdir: pathlib.Path, a) -> Result:
    """Two equal spheres (r 5 mm, E 5 MPa, e 0.5, mu 0.5, k_c 1e5 J/m^3) at their cohesive
    equilibrium overlap, no gravity; sphere 1 spins at 2 rad/s about y, across the normal:
    its spin after 0.02 s (friction at a net normal force near zero)."""
    mat = Mat(restitution=0.5, cohesion=1e5, tangential_reduce=reduce)
    r, w0, dt, steps = SPIN_DOWN["r"], SPIN_DOWN["w0"], SPIN_DOWN["dt"], SPIN_DOWN["steps"]
    o = cohesive_equilibrium_overlap(mat, r, r)
    x1, x2 = -(r - 0.5 * o), r - 0.5 * o
    lo, hi = (-0.05,) * 3, (0.05,) * 3
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r,
                    tangential_reduce=reduce) as sim:
        t = sim.add_material(mat.ours())
        sim.add_particles([[x1, 0, 0], [x2, 0, 0]], radius=r, material=t, omega=[[0, w0, 0], [0, 0, 0]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        w_ours = float(at["omega"][np.argsort(at["id"])[0], 1])
    tag = f"spin_down_reduce_{'on' if reduce else 'off'}"
    data = workdir / f"{tag}.data"
    write_data(data, [[x1, 0, 0], [x2, 0, 0]], np.zeros((2, 3)), r, mat.density, lo, hi,
               omega=[[0, w0, 0], [0, 0, 0]])
    text = script("spin_down.in", mat, dt, 0.5 * r, f"read_data       {data.name}", w0=w0, steps=steps)
    run = run_liggghts(text, workdir, tag, a.timeout)
    w_lig = float(run.result().split()[-1])
    sec, n, atoms = run.loops[-1]
    return Result(f"spin-down reduce {'on' if reduce else 'off'}", "w_y end [1/s]", w_ours, w_lig,
                  2 * steps / el, atoms * n / sec, f"w0 = {w0}, overlap {o:.6g} m; 2 spheres")


# ---- oblique wall impact -----------------------------------------------------------------------
WALL_IMPACT = dict(r=0.005, speed=1.0, angle=25.0, dt=1e-6, steps=10000)  # test_wall_contact.cpp


def case_wall_impact(workdir: pathlib.Path, a) -> Result:
    """A sphere (r 5 mm, E 5 MPa, e 0.9, mu 0.5) hits a plane at 1 m/s, 25 deg from the normal,
    no spin, no gravity: its spin after the impact, which the contact point's arm sets."""
    mat = Mat(restitution=0.9)
    r, dt, steps = WALL_IMPACT["r"], WALL_IMPACT["dt"], WALL_IMPACT["steps"]
    ang = math.radians(WALL_IMPACT["angle"])
    vx, vz = WALL_IMPACT["speed"] * math.sin(ang), -WALL_IMPACT["speed"] * math.cos(ang)
    z0 = r + 0.0005
    lo, hi = (-0.05, -0.05, -0.01), (0.05, 0.05, 0.05)
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=(lo, hi), threads=1, skin=0.5 * r) as sim:
        t = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (0, 0, 1), t)
        sim.add_particles([[0, 0, z0]], radius=r, material=t, v=[[vx, 0, vz]])
        t0 = time.perf_counter()
        sim.step(steps)
        el = time.perf_counter() - t0
        at = sim.extract_atoms()
        w_ours, v_ours = float(at["omega"][0, 1]), at["v"][0]
    text = script("wall_impact.in", mat, dt, 0.5 * r, region_box(lo, hi), z0=z0, diameter=2 * r,
                  density=mat.density, speed=WALL_IMPACT["speed"], angle=WALL_IMPACT["angle"],
                  vx=vx, vz=vz, steps=steps)
    run = run_liggghts(text, workdir, "wall_impact", a.timeout)
    words = run.result().split()
    w_lig, vx_lig, vz_lig = float(words[2]), float(words[4]), float(words[6])
    sec, n, atoms = run.loops[-1]
    return Result("wall impact 25 deg", "w_y end [1/s]", w_ours, w_lig, steps / el, atoms * n / sec,
                  f"v after: ours ({v_ours[0]:.5f}, {v_ours[2]:.5f}) LIG ({vx_lig:.5f}, {vz_lig:.5f}) m/s")


# ---- case b: pour/settle box -------------------------------------------------------------------


def write_data(path: pathlib.Path, x, v, r, density, lo, hi, omega=None) -> None:
    n = len(x)
    x, v = np.asarray(x, dtype=float).tolist(), np.asarray(v, dtype=float).tolist()
    w = np.zeros((n, 3)).tolist() if omega is None else np.asarray(omega, dtype=float).tolist()
    r = np.broadcast_to(np.asarray(r, dtype=float), (n,)).tolist()
    lo, hi, density = [float(c) for c in lo], [float(c) for c in hi], float(density)
    with open(path, "w") as f:
        f.write(f"afrlift case: {n} spheres\n\n{n} atoms\n1 atom types\n\n")
        for ax, name in enumerate("xyz"):
            f.write(f"{lo[ax]!r} {hi[ax]!r} {name}lo {name}hi\n")
        f.write("\nAtoms\n\n")
        for i in range(n):
            f.write(f"{i + 1} 1 {2 * r[i]!r} {density!r} {x[i][0]!r} {x[i][1]!r} {x[i][2]!r}\n")
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write(f"{i + 1} {v[i][0]!r} {v[i][1]!r} {v[i][2]!r} {w[i][0]!r} {w[i][1]!r} {w[i][2]!r}\n")


def box_steps(n: int, a) -> int:
    if a.box_steps:
        return a.box_steps
    return 200 if a.quick else (1000 if n <= 10000 else 400)


def box_warmup(a) -> int:
    """Untimed steps first, so the timed ones are of a packed, settling bed (0.3 s: the
    lattice has fallen and compacted; every sphere has contacts)."""
    if a.box_warmup:
        return a.box_warmup
    return 3000 if a.quick else 6000


def run_box_ours(n: int, threads: int, warmup: int, steps: int, repeats: int, seed: int = 1):
    """Our core on the box case; returns (wall-clock rates of the timed segments, mean z,
    ke_trans, particle-steps per CPU second of the whole run)."""
    mat = Mat()
    width, x, v = box_state(n, seed)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    with Simulation(dt=5e-5, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=threads,
                    skin=0.5 * BOX_RADIUS) as sim:
        c0 = time.process_time()
        t = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (1, 0, 0), t)
        sim.add_plane((width, 0, 0), (-1, 0, 0), t)
        sim.add_plane((0, 0, 0), (0, 1, 0), t)
        sim.add_plane((0, width, 0), (0, -1, 0), t)
        sim.add_plane((0, 0, 0), (0, 0, 1), t)
        sim.add_particles(x, radius=BOX_RADIUS, material=t, v=v)
        sim.step(warmup)
        rates = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            sim.step(steps)
            rates.append(sim.get_natoms() * steps / (time.perf_counter() - t0))
        cpu = n * (warmup + repeats * steps) / (time.process_time() - c0)
        at = sim.extract_atoms()
        return rates, float(at["x"][:, 2].mean()), sim.extract_variable("ke_trans"), cpu


def case_box(n: int, workdir: pathlib.Path, a) -> Result:
    steps, warmup = box_steps(n, a), box_warmup(a)
    rates, z_ours, ke_ours, cpu_ours = run_box_ours(n, 1, warmup, steps, a.repeats)
    mat = Mat()
    width, x, v = box_state(n, 1)
    lo, hi = (-0.01, -0.01, -0.01), (width + 0.01, width + 0.01, x[:, 2].max() + 0.1)
    data = workdir / f"box_{n}.data"
    write_data(data, x, v, BOX_RADIUS, mat.density, lo, hi)
    timed = "\n".join([f"run             {steps}"] * a.repeats)
    text = script("box.in", mat, 5e-5, 0.5 * BOX_RADIUS, f"read_data       {data.name}",
                  width=width, warmup=warmup, steps=steps, repeats=a.repeats, timed_runs=timed)
    run = run_liggghts(text, workdir, f"box_{n}", a.timeout)
    words = run.result().split()
    z_lig, ke_lig = float(words[4]), float(words[6])
    lig_rates = [atoms * s / sec for sec, s, atoms in run.loops[1:]]
    t_end = (warmup + a.repeats * steps) * 5e-5
    return Result(f"box N={n}", "mean z [m]", z_ours, z_lig, median_rate(rates),
                  median_rate(lig_rates),
                  f"t={t_end:.3g}s ke ours {ke_ours:.3g} LIG {ke_lig:.3g} J; "
                  f"rates ours {[f'{r:.3g}' for r in rates]} LIG {[f'{r:.3g}' for r in lig_rates]}",
                  cpu_ours=cpu_ours, cpu_lig=n * (warmup + a.repeats * steps) / run.cpu)


# ---- case c: heap ------------------------------------------------------------------------------
HEAP_RADIUS = 0.005


@dataclasses.dataclass(frozen=True)
class HeapSetup:
    half_width: float      # square plate, half side [m]
    n: int                 # spheres poured
    column: float          # radius of the pouring column [m]
    release: float         # height of the lowest layer of a batch [m]
    v0: float = 1.0        # downward speed of a batch [m/s]
    batch_steps: int = 600
    settle_steps: int = 20000
    dt: float = 5e-5
    rim: float = 0.01


def heap_setup(quick: bool) -> HeapSetup:
    if quick:
        return HeapSetup(half_width=0.07, n=700, column=0.02, release=0.18, settle_steps=10000)
    return HeapSetup(half_width=0.12, n=3000, column=0.03, release=0.25)


def plate_mesh(s: HeapSetup):
    """A square plate at z = 0 of side 2*half_width with a rim of height s.rim, as a grid of
    near-square cells so no triangle is thin; returns (vertices (V,3), triangles (T,3))."""
    verts, tris = [], []

    def quad(p0, p1, p2, p3):  # four corners in order
        base = len(verts)
        verts.extend([p0, p1, p2, p3])
        tris.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]])

    a = s.half_width
    m = max(1, round(2 * a / 0.02))
    c = np.linspace(-a, a, m + 1)
    for i in range(m):
        for j in range(m):
            quad((c[i], c[j], 0.0), (c[i + 1], c[j], 0.0), (c[i + 1], c[j + 1], 0.0),
                 (c[i], c[j + 1], 0.0))
    h = s.rim
    k = max(1, round(2 * a / h))
    e = np.linspace(-a, a, k + 1)
    for i in range(k):
        u0, u1 = e[i], e[i + 1]
        quad((u0, -a, 0), (u1, -a, 0), (u1, -a, h), (u0, -a, h))
        quad((u0, a, 0), (u1, a, 0), (u1, a, h), (u0, a, h))
        quad((-a, u0, 0), (-a, u1, 0), (-a, u1, h), (-a, u0, h))
        quad((a, u0, 0), (a, u1, 0), (a, u1, h), (a, u0, h))
    v = np.array(verts, dtype=float)
    t = np.array(tris, dtype=np.int32)
    # merge duplicate vertices (a closed, shared-edge mesh for both codes)
    key = np.round(v / 1e-9).astype(np.int64)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    return uniq * 1e-9, inv.reshape(-1)[t]


def write_stl(path: pathlib.Path, v, t) -> None:
    with open(path, "w") as f:
        f.write("solid plate\n")
        for tri in t:
            p = v[tri]
            nrm = np.cross(p[1] - p[0], p[2] - p[0])
            nrm /= np.linalg.norm(nrm)
            f.write(f"facet normal {nrm[0]:.9g} {nrm[1]:.9g} {nrm[2]:.9g}\n outer loop\n")
            for q in p:
                f.write(f"  vertex {q[0]:.12g} {q[1]:.12g} {q[2]:.12g}\n")
            f.write(" endloop\nendfacet\n")
        f.write("endsolid plate\n")


def heap_batches(s: HeapSetup, seed: int = 7):
    """Identical batches for both codes: two lattice layers in a disk of radius s.column."""
    g = np.arange(-s.column, s.column + 1e-12, 0.012)
    disk = np.array([(x, y) for x in g for y in g if x * x + y * y <= s.column ** 2])
    rng = np.random.default_rng(seed)
    batches, left = [], s.n
    while left > 0:
        pts = np.concatenate([np.column_stack([disk, np.full(len(disk), s.release + 0.012 * k)])
                              for k in range(2)])[:left]
        pts = pts + rng.uniform(-0.001, 0.001, size=pts.shape)
        batches.append(pts)
        left -= len(pts)
    return batches


def heap_angle(x, r, s: HeapSetup) -> float:
    """Angle [deg] of the heap from final positions: in radial bins of one diameter from the
    plate centre, the highest sphere top; straight-line fit z(rho) over 0.2 a .. a - 1.5 d."""
    a, d = s.half_width, 2 * HEAP_RADIUS
    on = (np.abs(x[:, 0]) < a) & (np.abs(x[:, 1]) < a) & (x[:, 2] > -0.005)
    rho = np.hypot(x[on, 0], x[on, 1])
    top = x[on, 2] + r[on]
    edges = np.arange(0.0, a + 1e-12, d)
    cen, ztop = [], []
    for lo_, hi_ in zip(edges[:-1], edges[1:]):
        sel = (rho >= lo_) & (rho < hi_)
        c = 0.5 * (lo_ + hi_)
        if sel.any() and 0.2 * a <= c <= a - 1.5 * d:
            cen.append(c)
            ztop.append(top[sel].max())
    if len(cen) < 3:
        return float("nan")
    slope = np.polyfit(cen, ztop, 1)[0]
    return math.degrees(math.atan(-slope))


def run_heap_ours(s: HeapSetup, mat: Mat, threads: int = 1, seed: int = 7):
    v, t = plate_mesh(s)
    span = s.half_width + 0.1
    lo, hi = (-span, -span, -0.08), (span, span, s.release + 0.1)
    batches = heap_batches(s, seed)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=threads,
                    skin=0.5 * HEAP_RADIUS) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_mesh(v, t, typ)
        # sinks where LIGGGHTS loses atoms: below the plate and along the sides of the domain
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], hi[1], -0.05))
        w = 0.01
        sim.add_sink((lo[0], lo[1], lo[2]), (lo[0] + w, hi[1], hi[2]))
        sim.add_sink((hi[0] - w, lo[1], lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], lo[1] + w, hi[2]))
        sim.add_sink((lo[0], hi[1] - w, lo[2]), (hi[0], hi[1], hi[2]))
        psteps, el = 0.0, 0.0
        for b in batches:
            sim.add_particles(b, radius=HEAP_RADIUS, material=typ,
                              v=np.tile([0.0, 0.0, -s.v0], (len(b), 1)))
            t0 = time.perf_counter()
            sim.step(s.batch_steps)
            el += time.perf_counter() - t0
            psteps += sim.get_natoms() * s.batch_steps
        t0 = time.perf_counter()
        sim.step(s.settle_steps)
        el += time.perf_counter() - t0
        psteps += sim.get_natoms() * s.settle_steps
        cpu = psteps / (time.process_time() - c0)
        at = sim.extract_atoms()
        return heap_angle(at["x"], at["radius"], s), psteps / el, len(at["x"]), at, cpu


def case_heap(mu_r: float, workdir: pathlib.Path, a, seed: int = 7) -> Result:
    s = heap_setup(a.quick)
    mat = Mat(rolling_friction=mu_r)
    ang_ours, pss_ours, n_ours, at, cpu_ours = run_heap_ours(s, mat, seed=seed)
    tag = f"heap_mur{mu_r}_seed{seed}"
    np.savez(workdir / f"{tag}_ours.npz", x=at["x"], radius=at["radius"], v=at["v"])
    v, t = plate_mesh(s)
    stl = workdir / "plate.stl"
    write_stl(stl, v, t)
    span = s.half_width + 0.1
    lo, hi = (-span, -span, -0.05), (span, span, s.release + 0.1)
    lines, first = [], 1
    for b in heap_batches(s, seed):
        last = first + len(b) - 1
        lines += [f"create_atoms    1 single {p[0]!r} {p[1]!r} {p[2]!r} units box" for p in b.tolist()]
        lines += [f"set             atom {first}*{last} diameter {2 * HEAP_RADIUS!r} density {mat.density!r}",
                  f"group           fresh id <> {first} {last}",
                  f"velocity        fresh set 0.0 0.0 {-s.v0!r} units box",
                  "group           fresh delete",
                  f"run             {s.batch_steps}"]
        first = last + 1
    dump = workdir / f"{tag}.dump"
    text = script("heap.in", mat, s.dt, 0.5 * HEAP_RADIUS, region_box(lo, hi), stl=stl.name,
                  v0=s.v0, batch_steps=s.batch_steps, batches="\n".join(lines),
                  settle_steps=s.settle_steps, dump=dump.name)
    run = run_liggghts(text, workdir, tag, a.timeout)
    run.result()
    xs = read_dump(dump)
    ang_lig = heap_angle(xs[:, 1:4], xs[:, 4], s)
    loops = run.loops[:-1]  # the last is `run 0`
    pss_lig = sum(st * at for _, st, at in loops) / sum(sec for sec, _, _ in loops)
    return Result(f"heap mu_r={mu_r} s{seed}", "angle [deg]", ang_ours, ang_lig, pss_ours, pss_lig,
                  f"N poured {s.n}, on plate+fallen: ours {n_ours} left, LIG {len(xs)} left; "
                  f"diff {ang_ours - ang_lig:+.2f} deg",
                  cpu_ours=cpu_ours, cpu_lig=sum(st * at for _, st, at in loops) / run.cpu)


def write_stl_mesh(path: pathlib.Path, v, t, name: str) -> None:
    write_stl(path, v, t)
    path.write_text(path.read_text().replace("solid plate", f"solid {name}"))


def radial_profile_angle(x, r, rho_min: float, d: float) -> float:
    """Angle [deg] of a heap on the plane z = 0 centred on the z axis: the highest sphere top
    in radial bins of one diameter d, a straight-line fit from rho_min out to the heap's toe
    (the first bin past rho_min whose top is below 3 d)."""
    rho = np.hypot(x[:, 0], x[:, 1])
    top = x[:, 2] + r
    on = x[:, 2] > -0.005
    cen, ztop = [], []
    for lo_ in np.arange(0.0, rho[on].max() + d, d):
        sel = on & (rho >= lo_) & (rho < lo_ + d)
        c = lo_ + 0.5 * d
        if not sel.any() or c < rho_min:
            continue
        if top[sel].max() < 3 * d:
            break
        cen.append(c)
        ztop.append(top[sel].max())
    if len(cen) < 3:
        return float("nan")
    return math.degrees(math.atan(-np.polyfit(cen, ztop, 1)[0]))


# ---- lifted cylinder ---------------------------------------------------------------------------
LIFT_RADIUS = 0.005


@dataclasses.dataclass(frozen=True)
class LiftSetup:
    n: int                      # spheres in the column
    tube_radius: float          # [m]
    tube_height: float          # [m]
    lift_speed: float = 0.25    # [m/s]
    settle_steps: int = 8000    # the column settles in the tube
    lift_steps: int = 24000     # the tube rises by lift_speed * lift_steps * dt
    final_steps: int = 20000    # the heap settles
    dt: float = 5e-5
    floor_half: float = 0.35    # half side of the domain around the axis [m]


def lift_setup(quick: bool) -> LiftSetup:
    if quick:
        return LiftSetup(n=800, tube_radius=0.05, tube_height=0.25, lift_steps=20000,
                         final_steps=10000, floor_half=0.25)
    return LiftSetup(n=5000, tube_radius=0.1, tube_height=0.3)


def tube_mesh(radius: float, height: float, segments: int = 64, ring: float = 0.02):
    """An open cylinder about the z axis from z = 0 to height: (V, 3) vertices, (T, 3) triangles."""
    rings = max(1, round(height / ring))
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    zs = np.linspace(0.0, height, rings + 1)
    v = np.array([[radius * np.cos(a), radius * np.sin(a), z] for z in zs for a in ang])
    t = []
    for k in range(rings):
        for j in range(segments):
            a, b = k * segments + j, k * segments + (j + 1) % segments
            t += [[a, b, b + segments], [a, b + segments, a + segments]]
    return v, np.array(t, dtype=np.int32)


def lift_column(s: LiftSetup, seed: int = 3):
    """A jittered lattice of s.n spheres inside the tube, lowest layers first: (n, 3)."""
    sp = 2 * LIFT_RADIUS + 0.0005
    reach = s.tube_radius - LIFT_RADIUS - 0.001
    g = np.arange(-reach, reach + 1e-12, sp)
    disk = np.array([(x, y) for x in g for y in g if x * x + y * y <= reach ** 2])
    layers = math.ceil(s.n / len(disk))
    pts = np.concatenate([np.column_stack([disk, np.full(len(disk), LIFT_RADIUS + 0.001 + k * sp)])
                          for k in range(layers)])[:s.n]
    if pts[:, 2].max() + LIFT_RADIUS > s.tube_height:
        raise ValueError(f"{s.n} spheres do not fit in a tube of height {s.tube_height} m")
    rng = np.random.default_rng(seed)
    return pts + rng.uniform(-0.0002, 0.0002, size=pts.shape)


def run_lift_ours(s: LiftSetup, mat: Mat, x0, lo, hi):
    v, t = tube_mesh(s.tube_radius, s.tube_height)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * LIFT_RADIUS) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_plane((0, 0, 0), (0, 0, 1), typ)
        tube = sim.add_mesh(v, t, typ)
        w = 0.01  # where LIGGGHTS loses atoms: along the sides of the domain
        sim.add_sink((lo[0], lo[1], lo[2]), (lo[0] + w, hi[1], hi[2]))
        sim.add_sink((hi[0] - w, lo[1], lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_sink((lo[0], lo[1], lo[2]), (hi[0], lo[1] + w, hi[2]))
        sim.add_sink((lo[0], hi[1] - w, lo[2]), (hi[0], hi[1], hi[2]))
        sim.add_particles(x0, radius=LIFT_RADIUS, material=typ)
        psteps, el = 0.0, 0.0
        for k, steps in enumerate((s.settle_steps, s.lift_steps, s.final_steps)):
            if k > 0:  # lift, then stop
                sim.set_motion(tube, Translation((0.0, 0.0, s.lift_speed)) if k == 1 else None)
            t0 = time.perf_counter()
            sim.step(steps)
            el += time.perf_counter() - t0
            psteps += sim.get_natoms() * steps
        cpu = psteps / (time.process_time() - c0)
        return sim.extract_atoms(), psteps / el, cpu


def case_lift(mu_r: float, model: str, workdir: pathlib.Path, a) -> Result:
    """A column in a tube on a plane; the tube is lifted and the column collapses into a heap:
    its angle (radial_profile_angle from the tube radius out)."""
    s = lift_setup(a.quick)
    mat = Mat(rolling_friction=mu_r, rolling_model=model)
    x0 = lift_column(s)
    top = s.tube_height + s.lift_speed * s.lift_steps * s.dt + 0.05
    lo, hi = (-s.floor_half, -s.floor_half, -0.02), (s.floor_half, s.floor_half, top)
    at, pss_ours, cpu_ours = run_lift_ours(s, mat, x0, lo, hi)
    tag = f"lift_mur{mu_r}_{model}"
    np.savez(workdir / f"{tag}_ours.npz", x=at["x"], radius=at["radius"], v=at["v"])
    d = 2 * LIFT_RADIUS
    ang_ours = radial_profile_angle(at["x"], at["radius"], s.tube_radius * 0.5, d)
    v, t = tube_mesh(s.tube_radius, s.tube_height)
    stl = workdir / "tube.stl"
    write_stl_mesh(stl, v, t, "tube")
    data = workdir / f"lift_{s.n}.data"
    write_data(data, x0, np.zeros_like(x0), LIFT_RADIUS, mat.density, lo, hi)
    dump = workdir / f"{tag}.dump"
    text = script("lift.in", mat, s.dt, 0.5 * LIFT_RADIUS, f"read_data       {data.name}",
                  stl=stl.name, lift_speed=s.lift_speed, settle_steps=s.settle_steps,
                  lift_steps=s.lift_steps, final_steps=s.final_steps, dump=dump.name)
    run = run_liggghts(text, workdir, tag, a.timeout)
    run.result()
    xs = read_dump(dump)
    ang_lig = radial_profile_angle(xs[:, 1:4], xs[:, 4], s.tube_radius * 0.5, d)
    loops = run.loops[:-1]  # the last is `run 0`
    work = sum(st * n for _, st, n in loops)
    zmax_ours, zmax_lig = float((at["x"][:, 2] + at["radius"]).max()), float((xs[:, 3] + xs[:, 4]).max())
    return Result(f"lift {model} mu_r={mu_r}", "angle [deg]", ang_ours, ang_lig, pss_ours,
                  work / sum(sec for sec, _, _ in loops),
                  f"N {s.n}; heap top ours {zmax_ours:.3f} LIG {zmax_lig:.3f} m; left ours "
                  f"{len(at['x'])} LIG {len(xs)}; diff {ang_ours - ang_lig:+.2f} deg",
                  cpu_ours=cpu_ours, cpu_lig=work / run.cpu)


# ---- rotating mesh drum ------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class DrumSetup:
    n: int = 3000
    radius: float = 0.15        # drum radius [m]
    width: float = 0.10         # along the axis (y) [m]
    segments: int = 60          # around
    rings: int = 7              # along the axis: 2 * 60 * 7 + 2 * 60 = 960 triangles
    omega: float = 2 * math.pi / 3  # [rad/s] about +y
    r: float = 0.005
    dt: float = 2e-5
    warmup: int = 25000         # 0.5 s: the bed has fallen and turns with the drum
    steps: int = 5000           # per timed segment


def drum_setup(quick: bool) -> DrumSetup:
    return DrumSetup(n=1000, warmup=10000, steps=2000) if quick else DrumSetup()


def drum_mesh(s: DrumSetup):
    """A closed cylinder about the y axis through the origin (side in rings, fan end caps)."""
    ang = np.linspace(0, 2 * np.pi, s.segments, endpoint=False)
    ys = np.linspace(-s.width / 2, s.width / 2, s.rings + 1)
    m = s.segments
    v = [[s.radius * math.cos(a), y, s.radius * math.sin(a)] for y in ys for a in ang]
    v += [[0.0, -s.width / 2, 0.0], [0.0, s.width / 2, 0.0]]
    t = []
    for k in range(s.rings):
        for j in range(m):
            a, b = k * m + j, k * m + (j + 1) % m
            t += [[a, b, b + m], [a, b + m, a + m]]
    c0, c1, last = len(v) - 2, len(v) - 1, s.rings * m
    for j in range(m):
        t += [[c0, (j + 1) % m, j], [c1, last + j, last + (j + 1) % m]]
    return np.array(v, dtype=float), np.array(t, dtype=np.int32)


def drum_fill(s: DrumSetup, seed: int = 5):
    """A jittered lattice of s.n spheres in the lower part of the drum: (n, 3)."""
    sp = 2 * s.r + 0.0005
    reach = s.radius - s.r - 0.002
    g = np.arange(-reach, reach + 1e-12, sp)
    gy = np.arange(-s.width / 2 + s.r + 0.001, s.width / 2 - s.r - 0.001 + 1e-12, sp)
    pts = np.array([(x, y, z) for z in g for x in g for y in gy if x * x + z * z <= reach ** 2])
    if len(pts) < s.n:
        raise ValueError(f"{s.n} spheres do not fit in the drum")
    pts = pts[np.argsort(pts[:, 2], kind="stable")][:s.n]
    rng = np.random.default_rng(seed)
    return pts + rng.uniform(-0.0002, 0.0002, size=pts.shape)


def bed_angle(xcm: float, zcm: float) -> float:
    """Angle [deg] of the bed's centre of mass from straight below the axis (towards +x)."""
    return math.degrees(math.atan2(xcm, -zcm))


def case_drum(workdir: pathlib.Path, a) -> Result:
    s = drum_setup(a.quick)
    mat = Mat()
    x0 = drum_fill(s)
    span = s.radius + 0.02
    lo, hi = (-span, -s.width / 2 - 0.02, -span), (span, s.width / 2 + 0.02, span)
    v, t = drum_mesh(s)
    with Simulation(dt=s.dt, gravity=(0, 0, -GRAVITY), domain=(lo, hi), threads=1,
                    skin=0.5 * s.r) as sim:
        c0 = time.process_time()
        typ = sim.add_material(mat.ours())
        sim.add_mesh(v, t, typ, motion=Rotation((0, 0, 0), (0, 1, 0), s.omega))
        sim.add_particles(x0, radius=s.r, material=typ)
        sim.step(s.warmup)
        rates = []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            sim.step(s.steps)
            rates.append(s.n * s.steps / (time.perf_counter() - t0))
        cpu_ours = s.n * (s.warmup + a.repeats * s.steps) / (time.process_time() - c0)
        at = sim.extract_atoms()
        ang_ours = bed_angle(float(at["x"][:, 0].mean()), float(at["x"][:, 2].mean()))
        ke_ours = sim.extract_variable("ke_trans")
    stl = workdir / "drum.stl"
    write_stl_mesh(stl, v, t, "drum")
    data = workdir / f"drum_{s.n}.data"
    write_data(data, x0, np.zeros_like(x0), s.r, mat.density, lo, hi)
    timed = "\n".join([f"run             {s.steps}"] * a.repeats)
    text = script("drum.in", mat, s.dt, 0.5 * s.r, f"read_data       {data.name}", stl=stl.name,
                  period=2 * math.pi / s.omega, warmup=s.warmup, repeats=a.repeats,
                  steps=s.steps, timed_runs=timed)
    run = run_liggghts(text, workdir, f"drum_{s.n}", a.timeout)
    words = run.result().split()
    ang_lig, ke_lig = bed_angle(float(words[4]), float(words[6])), float(words[8])
    lig_rates = [n * st / sec for sec, st, n in run.loops[1:]]
    return Result(f"drum N={s.n}", "bed angle [deg]", ang_ours, ang_lig, median_rate(rates),
                  median_rate(lig_rates),
                  f"{len(t)} triangles; ke ours {ke_ours:.3g} LIG {ke_lig:.3g} J; rates ours "
                  f"{[f'{r:.3g}' for r in rates]} LIG {[f'{r:.3g}' for r in lig_rates]}",
                  cpu_ours=cpu_ours, cpu_lig=s.n * (s.warmup + a.repeats * s.steps) / run.cpu)


def read_dump(path: pathlib.Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    k = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    return np.array([[float(w) for w in l.split()] for l in lines[k + 1:] if l.strip()])


# ---- main ----------------------------------------------------------------------------------------
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller N, fewer steps")
    ap.add_argument("--cases", default="restitution,spin_down,wall_impact,box,heap,lift,drum",
                    help="comma list of restitution, spin_down, wall_impact, box, heap, lift, drum")
    ap.add_argument("--box-n", default=None, help="comma list of N for the box (default 2000,10000,50000; quick 500,2000)")
    ap.add_argument("--box-steps", type=int, default=0, help="steps per timed segment (default by N)")
    ap.add_argument("--box-warmup", type=int, default=0, help="untimed steps first (default 6000, quick 3000)")
    ap.add_argument("--repeats", type=int, default=3, help="timed segments per box run (median)")
    ap.add_argument("--mu-r", default="0,0.3", help="comma list of rolling friction for the heap")
    ap.add_argument("--heap-seeds", default="7", help="comma list of seeds of the heap batches' jitter "
                    "(one heap is one realisation: its angle scatters by a few degrees)")
    ap.add_argument("--lift-mu-r", default="0.1,0.3", help="comma list of rolling friction for the lifted cylinder")
    ap.add_argument("--lift-models", default="cdt,epsd2", help="comma list of rolling models for the lifted cylinder")
    ap.add_argument("--workdir", default=None, help="where LIGGGHTS scripts and outputs go")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds per LIGGGHTS run")
    a = ap.parse_args(argv)
    workdir = pathlib.Path(a.workdir or tempfile.mkdtemp(prefix="afrlift_vs_liggghts_"))
    workdir.mkdir(parents=True, exist_ok=True)
    print(f"workdir {workdir}; LIGGGHTS: {subprocess.run(['liggghts', '-h'], capture_output=True, text=True).stdout.splitlines()[0]}")
    cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    jobs: list[tuple[str, Callable[[], Result]]] = []
    if "restitution" in cases:
        jobs += [(f"restitution {e}", (lambda e=e: case_restitution(e, workdir, a))) for e in (0.2, 0.5, 0.9)]
    if "spin_down" in cases:
        jobs += [(f"spin-down reduce {r}", (lambda r=r: case_spin_down(r, workdir, a))) for r in (False, True)]
    if "wall_impact" in cases:
        jobs.append(("wall impact", lambda: case_wall_impact(workdir, a)))
    if "box" in cases:
        ns = [int(n) for n in (a.box_n or ("500,2000" if a.quick else "2000,10000,50000")).split(",")]
        jobs += [(f"box {n}", (lambda n=n: case_box(n, workdir, a))) for n in ns]
    if "lift" in cases:
        jobs += [(f"lift {m} {mod}", (lambda m=float(m), mod=mod: case_lift(m, mod, workdir, a)))
                 for m in a.lift_mu_r.split(",") for mod in a.lift_models.split(",")]
    if "drum" in cases:
        jobs.append(("drum", lambda: case_drum(workdir, a)))
    if "heap" in cases:
        jobs += [(f"heap {m} seed {sd}", (lambda m=float(m), sd=int(sd): case_heap(m, workdir, a, sd)))
                 for m in a.mu_r.split(",") for sd in a.heap_seeds.split(",")]
    results = []
    for name, job in jobs:
        before = load()
        print(f"[{name}] load {before}", flush=True)
        res = job()
        res.note += f" [load {before}->{load()}]"
        print(res.line(), flush=True)
        results.append(res)
    print("\n" + HEADER)
    for res in results:
        print(res.line())
    print(f"uptime: {subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
