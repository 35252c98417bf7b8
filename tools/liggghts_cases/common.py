"""What the LIGGGHTS comparison cases share: the material, the result line, the filling of the
input templates of tools/liggghts/, running `liggghts` and reading what it writes.

Not a command line: tools/compare_liggghts.py and tools/dem_profile_case.py import this package
from their own folder (tools/ on sys.path, as tools/dem_cases.py)."""
from __future__ import annotations

import dataclasses
import os
import pathlib
import re
import resource
import string
import subprocess

import numpy as np

from afrlift.dem import Material

TEMPLATES = pathlib.Path(__file__).resolve().parents[1] / "liggghts"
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


def write_stl_mesh(path: pathlib.Path, v, t, name: str) -> None:
    write_stl(path, v, t)
    path.write_text(path.read_text().replace("solid plate", f"solid {name}"))


def read_dump(path: pathlib.Path) -> np.ndarray:
    lines = path.read_text().splitlines()
    k = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
    return np.array([[float(w) for w in l.split()] for l in lines[k + 1:] if l.strip()])

