"""One seeded case of tools/fuzz_dem.py: random and hostile arguments to the DEM API.

Not a command line: tools/fuzz_dem.py imports it from its own folder and runs each case in a
watched worker process. Case i of seed s draws from numpy's default_rng([s, i]) in a fixed
order (constructor, materials, walls, belt, motions, particles, steps and reads), so a case
replays on its own.
"""
from __future__ import annotations

import collections
import math
import os
import sys
import threading
import warnings

# particle-steps one case may run (natoms x steps summed over its step calls)
STEP_BUDGET = 40_000


# ---- argument generators ------------------------------------------------------------------
class Gen:
    """Random arguments, hostile with probability ``p_bad``."""

    def __init__(self, rng, p_bad: float) -> None:
        self.rng = rng
        self.p_bad = p_bad

    def bad(self) -> bool:
        return bool(self.rng.random() < self.p_bad)

    def pick(self, options):
        return options[int(self.rng.integers(len(options)))]

    def real(self, good):
        import numpy as np
        if not self.bad():
            return good
        return self.pick([0.0, -good, math.nan, math.inf, -math.inf, 1e-300, 1e300, True, None,
                          "1", np.float32(good), np.int64(1), good * 1e6, [good], 2 ** 70])

    def integer(self, good):
        import numpy as np
        if not self.bad():
            return good
        return self.pick([-1, 0, 2 ** 31, 2 ** 63, -2 ** 40, True, 1.5, math.nan, None,
                          np.int64(good), np.uint8(good % 256), "0", good + 1000])

    def vec3(self, good):
        import numpy as np
        if not self.bad():
            return list(good)
        g = list(good)
        return self.pick([[math.nan, 0, 0], [math.inf] * 3, [0, 0], [[0, 0, 0]], "abc",
                          [1e308, -1e308, 1e308], np.zeros(3, dtype=bool), g + [1.0],
                          [True, False, True], None])

    def points(self, n, lo, hi):
        import numpy as np
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        x = lo + (hi - lo) * self.rng.random((n, 3))
        if self.bad():
            k = int(self.rng.integers(max(n, 1)))
            if n:
                x[k] = self.pick([np.nan, np.inf, -1e300, hi[0] + 10.0, 1e308])
            else:
                x = self.pick([np.zeros((2, 2)), np.zeros((0, 3)), np.zeros((1, 3, 1)), "x"])
        return x


# ---- one case ---------------------------------------------------------------------------------
class Case:
    def __init__(self, seed: int, index: int, tmp: str) -> None:
        import numpy as np
        self.rng = np.random.default_rng([seed, index])
        self.g = Gen(self.rng, p_bad=float(self.rng.choice([0.05, 0.15, 0.3])))
        self.tmp = tmp
        self.calls = collections.Counter()
        self.findings: list[dict] = []
        self.budget = STEP_BUDGET
        self.verbose = False

    def attempt(self, kind: str, fn):
        """Calls fn(); a refusal is ValueError/RuntimeError with a message. Returns (ok, value)."""
        try:
            value = fn()
        except (ValueError, RuntimeError) as e:
            self.calls[kind + ":refused"] += 1
            if self.verbose:
                print(f"  {kind} refused: {type(e).__name__}: {e}"[:400], file=sys.stderr)
            if not str(e).strip():
                self.findings.append({"kind": "unexpected", "call": kind,
                                      "error": f"{type(e).__name__} with an empty message"})
            return False, None
        except Exception as e:  # noqa: BLE001 -- any other type is a finding
            self.calls[kind + ":unexpected"] += 1
            self.findings.append({"kind": "unexpected", "call": kind,
                                  "error": f"{type(e).__name__}: {e}"[:300]})
            return False, None
        self.calls[kind + ":ok"] += 1
        return True, value

    def check_state(self, sim, after: str) -> None:
        import numpy as np
        ok, atoms = self.attempt("extract_atoms", sim.extract_atoms)
        if not ok:
            return
        for key in ("x", "v", "omega", "radius", "mass"):
            if not np.all(np.isfinite(atoms[key])):
                self.findings.append({"kind": "nan", "call": after,
                                      "error": f"non-finite {key} after a successful step"})
                return

    def step(self, sim, n_req) -> None:
        import numpy as np
        natoms = sim.get_natoms() if sim._h is not None else 0
        n = n_req
        if isinstance(n_req, (int, np.integer)) and not isinstance(n_req, bool) and n_req > 0:
            n = int(min(n_req, max(1, self.budget // max(1, natoms))))
            if self.budget <= 0:
                return
            self.budget -= n * max(1, natoms)
        ok, _ = self.attempt("step", lambda: sim.step(n))
        if ok:
            self.check_state(sim, "step")

    def run(self) -> None:
        import numpy as np
        from afrlift.dem import Simulation
        g, rng = self.g, self.rng
        self.p_bad, g.p_bad = g.p_bad, g.p_bad / 4
        size = float(rng.choice([0.2, 1.0, 5.0]))
        lo, hi = [0.0, 0.0, 0.0], [size, size, size]
        domain = (g.vec3(lo), g.vec3(hi))
        if g.bad():
            domain = g.pick([((0, 0, 0), (2 ** 22 + .5, 2 ** 21 + .5, 2 ** 21 + .5)),
                             ((-1e308, 0, 0), (1e308, 1, 1)), ((0, 0, 0), (0, 1, 1)),
                             ((1, 1, 1), (0, 0, 0)), ((0, 0, 0),), None, ((0, 0, 0), (1e-300,) * 3)])
        periodic = [bool(rng.random() < 0.3) for _ in range(3)]
        if g.bad():
            periodic = g.pick([5, [True], None, "yes", [1, 2, 3, 4]])
        kwargs = dict(dt=g.real(float(rng.choice([1e-6, 1e-5, 5e-5]))), domain=domain,
                      periodic=periodic, threads=g.integer(int(rng.choice([1, 2]))),
                      skin=None if rng.random() < 0.5 else g.real(float(rng.choice([1e-3, 1e-2]))),
                      max_dt_fraction=g.real(0.3), max_speed=g.real(100.0),
                      hertz_velocity=g.real(2.0))
        ok, sim = self.attempt("Simulation", lambda: Simulation(**kwargs))
        if not ok:
            return
        try:
            self.build_and_run(sim)
        finally:
            self.attempt("close", sim.close)
            self.attempt("after_close", lambda: sim.step(1))

    def build_and_run(self, sim) -> None:
        """Materials, walls, a belt, motions, particles, then steps and reads, each drawn from
        the case's generator in this order (the order fixes what a seed draws)."""
        import numpy as np
        g, rng = self.g, self.rng
        lo, hi = (np.asarray(sim.domain[0]), np.asarray(sim.domain[1]))
        span = hi - lo
        types = self.add_materials(sim)
        g.p_bad = self.p_bad  # constructor and materials were drawn less hostile, so most cases build
        if not types:
            self.attempt("add_material", lambda: sim.add_material(g.pick([None, 1.0, "wood"])))
            return
        t = types[0]
        self.set_pairs_and_air(sim, types)
        meshes = self.add_walls(sim, t, lo, hi)
        belt = self.add_belt(sim, lo, span)
        self.set_motions(sim, meshes, belt, lo, span)
        if rng.random() < 0.3:
            self.attempt("add_sink", lambda: sim.add_sink(g.vec3(lo), g.vec3(lo + 0.1 * span)))
        self.add_particles(sim, t, meshes, lo, hi, span)
        self.run_and_read(sim, t, belt, lo, span)

    def add_materials(self, sim) -> list:
        """One or two materials (drawn less hostile); returns the type ids the core gave."""
        from afrlift.dem import Material
        g, rng = self.g, self.rng
        types = []
        for _ in range(int(rng.integers(1, 3))):
            ok, m = self.attempt("Material", lambda: Material(
                young=g.real(float(rng.choice([1e6, 5e6, 1e8]))), poisson=g.real(0.3),
                density=g.real(float(rng.choice([100.0, 700.0, 2500.0]))),
                restitution=g.real(0.5), friction=g.real(0.5),
                rolling_friction=g.real(float(rng.choice([0.0, 0.1]))),
                rolling_model=g.pick(["cdt", "epsd2"]) if not g.bad() else g.pick(["x", 1, None]),
                cohesion=g.real(float(rng.choice([0.0, 100.0])))))
            if ok:
                ok, t = self.attempt("add_material", lambda: sim.add_material(m))
                if ok:
                    types.append(t)
        return types

    def set_pairs_and_air(self, sim, types: list) -> None:
        g, rng = self.g, self.rng
        t = types[0]
        if len(types) > 1 or g.bad():
            self.attempt("set_pair", lambda: sim.set_pair(g.integer(t), g.integer(types[-1]),
                                                          restitution=g.real(0.4), friction=g.real(0.3)))
        if rng.random() < 0.3:
            self.attempt("set_air", lambda: sim.set_air(density=g.real(1.2), viscosity=g.real(1.8e-5),
                                                        velocity=g.vec3((0, 0, 0))))

    def add_walls(self, sim, t, lo, hi) -> list:
        """A floor plane and a few triangle meshes; returns the mesh ids."""
        import numpy as np
        g, rng = self.g, self.rng
        self.attempt("add_plane", lambda: sim.add_plane(g.vec3(lo), g.vec3((0, 0, 1)), g.integer(t)))
        meshes = []
        for _ in range(int(rng.integers(0, 3))):
            nv = int(rng.integers(3, 7))
            verts = g.points(nv, lo, hi)
            tris = rng.integers(0, nv, size=(int(rng.integers(1, 5)), 3)).astype(np.int64)
            if g.bad():
                tris = g.pick([tris + 2 ** 32, -tris - 1, tris.astype(float), tris.astype(bool),
                               tris[:, :2], np.zeros((0, 3), np.int64)])
            ok, mesh = self.attempt("add_mesh", lambda: sim.add_mesh(verts, tris, g.integer(t)))
            if ok:
                meshes.append(mesh)
        return meshes

    def add_belt(self, sim, lo, span):
        """Sometimes a belt (the id, else None), and frames of its path at drawn arc lengths."""
        from afrlift.dem import Arc, BeltPath, Line
        g, rng = self.g, self.rng
        belt = None
        if rng.random() < 0.4:
            r = 0.1 * span.min() if not g.bad() else g.pick([0.0, -1.0, math.nan, math.inf, 1e300])
            c = lo + 0.5 * span
            segs = [Line((c[0] + 0.1, c[2]), (c[0] + 0.1, c[2] + 0.1)),
                    Arc((c[0], c[2] + 0.1), 0.1, 0.0, math.pi),
                    Line((c[0] - 0.1, c[2] + 0.1), (c[0] - 0.1, c[2])),
                    Arc((c[0], c[2]), 0.1, math.pi, math.pi)]
            if g.bad():
                segs = g.pick([segs[:2], [], [Arc((0, 0), r, 0.0, 2 * math.pi)],
                               [Line((0, 0), (0, 0))], [Arc((0, 0), r, 0.0, math.nan)], ["x"]])
            ok, belt = self.attempt("add_belt", lambda: sim.add_belt(
                BeltPath(segs), speed=g.real(1.0), acceleration=g.real(1.0)))
            s_arg = rng.normal(size=int(rng.integers(0, 5))) if not g.bad() else \
                g.pick([math.nan, -math.inf, 1e300, [[0.1, 0.2]], "x", None, [0.1, math.nan]])
            self.attempt("belt_path_frames", lambda: BeltPath(segs).frames(s_arg))
        return belt

    def set_motions(self, sim, meshes: list, belt, lo, span) -> None:
        from afrlift.dem import BeltMotion, Rotation, Translation
        g, rng = self.g, self.rng
        for mesh in meshes:
            kind = rng.integers(4)
            if kind == 0:
                motion = lambda: Translation(g.vec3((0.0, 0.0, float(rng.normal()))))  # noqa: E731
            elif kind == 1:
                motion = lambda: Rotation(g.vec3(lo + 0.5 * span), g.vec3((0, 0, 1)),  # noqa: E731
                                          g.real(float(rng.normal())))
            elif kind == 2 and belt is not None:
                motion = lambda: BeltMotion(g.integer(belt), g.real(0.05))  # noqa: E731
            else:
                motion = lambda: None  # noqa: E731
            self.attempt("set_motion", lambda: sim.set_motion(g.integer(mesh), motion()))
            self.attempt("belt_frame_of_mesh", lambda: sim.belt_frame_of_mesh(g.integer(mesh)))

    def add_particles(self, sim, t, meshes: list, lo, hi, span) -> None:
        """Particles by position, then insertions into boxes or a mesh."""
        import numpy as np
        g, rng = self.g, self.rng
        r_good = float(rng.choice([0.002, 0.005, 0.01])) * min(1.0, span.min() / 0.2)
        n = int(rng.integers(0, 60))
        radius = g.real(r_good) if rng.random() < 0.7 else \
            np.where(rng.random(n) < g.p_bad, float(g.pick([0.0, -1.0, np.nan, 1e-12, 1e3])),
                     r_good * (1 + rng.random(n)))
        x = g.points(n, lo + 0.1 * span, hi - 0.1 * span)
        v = None if rng.random() < 0.5 else g.points(n, (-1, -1, -1), (1, 1, 1))
        self.attempt("add_particles", lambda: sim.add_particles(x, radius, g.integer(t), v=v))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the shortfall warning is the expected answer
            for _ in range(int(rng.integers(0, 3))):
                box_lo = lo + span * rng.random(3) * 0.5
                # edges of at most 20 radii: a full box holds a few thousand particles, so a
                # hostile count ends at the full box in about a second (a box of 50 litres of
                # 2.5 mm spheres is a legitimate fill of minutes, not a hang)
                box_hi = box_lo + np.minimum(span * 0.5 * rng.random(3), 20 * r_good)
                radii = [r_good, 0.5 * r_good] if rng.random() < 0.5 else [r_good]
                fr = [0.5, 0.5] if len(radii) == 2 else [1.0]
                amount = {"count": g.integer(int(rng.integers(1, 50)))} if rng.random() < 0.5 else \
                    {"mass": g.real(float(1e3 * r_good ** 3))}
                if g.bad():
                    amount = g.pick([{"count": 10 ** 7}, {"mass": math.inf}, {"mass": 1e30},
                                     {"count": 5, "mass": 1.0}, {}])
                target = meshes[0] if meshes and rng.random() < 0.3 else None
                if target is None:
                    self.attempt("insert_box", lambda: sim.insert_box(
                        g.vec3(box_lo), g.vec3(box_hi), radii, fr, g.integer(t),
                        seed=g.integer(int(rng.integers(100))), **amount))
                else:
                    self.attempt("insert_mesh", lambda: sim.insert_mesh(
                        g.integer(target), radii, fr, g.integer(t), **amount))

    def run_and_read(self, sim, t, belt, lo, span) -> None:
        """Steps with reads between them, sometimes a VTK file, sometimes a second thread."""
        g, rng = self.g, self.rng
        for _ in range(int(rng.integers(1, 4))):
            self.step(sim, g.integer(int(rng.integers(1, 300))))
            self.attempt("extract_variable", lambda: sim.extract_variable(
                g.pick(["time", "ke", "pairs", "natoms", "mass"]) if not g.bad() else
                g.pick(["", "nope", "\x00", "time" * 1000, 3])))
            self.attempt("timestep_limits", sim.timestep_limits)
            if belt is not None and rng.random() < 0.5:
                self.attempt("set_belt_speed", lambda: sim.set_belt_speed(g.integer(belt), g.real(0.5)))
        if rng.random() < 0.2:
            self.attempt("write_vtk", lambda: sim.write_vtk(os.path.join(self.tmp, "case")))
        if rng.random() < 0.25:
            self.threads(sim, t, lo, span)

    def threads(self, sim, t, lo, span) -> None:
        """A step in a second thread while this one adds particles, reads, or closes."""
        errors, stepped = [], []
        natoms = max(1, sim.get_natoms())
        n = max(1, min(500, self.budget // natoms))
        self.budget -= n * natoms

        def stepper():
            try:
                sim.step(n)
                stepped.append(True)
            except (ValueError, RuntimeError):
                pass
            except Exception as e:  # noqa: BLE001
                errors.append(f"{type(e).__name__}: {e}")

        th = threading.Thread(target=stepper)
        th.start()
        what = self.rng.integers(3)
        if what == 0:
            x = lo + span * (0.4 + 0.2 * self.rng.random((3, 3)))
            self.attempt("add_particles_during_step", lambda: sim.add_particles(x, 1e-3, t))
        elif what == 1:
            self.attempt("extract_atoms_during_step", sim.extract_atoms)
        else:
            self.attempt("close_during_step", sim.close)
        th.join()
        for e in errors:
            self.findings.append({"kind": "unexpected", "call": "step_in_thread", "error": e[:300]})
        if stepped and sim._h is not None:
            self.check_state(sim, "step_in_thread")
