"""The Python face of the DEM core, shaped like LIGGGHTS' Python API where it makes sense
(``step(n)``, ``extract_atoms()``, ``get_natoms()``, ``extract_variable(name)``).

Every array crossing the boundary is checked (shape, dtype, finiteness) and copied into a
contiguous buffer (:mod:`afrlift.dem._arguments`); the core checks values again and answers
with a status code, which becomes an exception carrying the core's message
(:mod:`afrlift.dem.errors`). Nothing the core owns is ever exposed.

Calls on one Simulation are serialised by a lock: cffi releases the GIL inside the core, so
without it a second thread could add particles during a step, or free the handle under it.
``close()`` waits for the running call to return.
"""
from __future__ import annotations

import os
import threading
from typing import Optional, Sequence, Union

import numpy as np

from afrlift.dem._arguments import (as_int32, as_per_particle, as_real, as_rows3, as_vec3,
                                    domain_box, double_ptr, int64_ptr, int_ptr, pair_overrides,
                                    periodic_flags)
from afrlift.dem._library import ffi, lib
from afrlift.dem.contact_material import Material
from afrlift.dem.errors import DemError, error_for
from afrlift.dem.insertion import InsertionReport, insertion_arguments
from afrlift.dem.motion import BeltMotion, BeltPath, Rotation, Translation


class Simulation:
    """A DEM simulation of spheres and triangle-mesh walls (SI units).

    Parameters
    ----------
    dt : time step [s]; refused at the first ``step`` if above ``max_dt_fraction`` of the
        smaller of the Rayleigh and Hertz times of the smallest particle of each material.
    gravity : (3,) [m/s^2].
    domain : (lo, hi), each (3,) [m]; particles leaving it on a non-periodic axis stop the run.
    periodic : three booleans.
    threads : OpenMP threads (results do not depend on it).
    skin : neighbour-list skin [m]; default half the smallest radius.
    max_dt_fraction, max_speed, hertz_velocity : the limits above; a particle faster than
        ``max_speed`` [m/s] stops the run as blown up; ``hertz_velocity`` is the impact speed
        of the Hertz-time estimate.
    tangential_reduce : LIGGGHTS' ``cohesion sjkr tangential_reduce``, for every contact. False
        (LIGGGHTS' default): the Coulomb limit of the tangential force is mu |Fn| with Fn the
        Hertz force and its damping; True: mu |Fn - k_c A|, the SJKR cohesion included, which
        leaves a contact at its cohesive equilibrium without friction.

    Examples
    --------
    >>> from afrlift.dem import Simulation, Material
    >>> with Simulation(dt=1e-5, domain=((0, 0, 0), (1, 1, 1))) as sim:
    ...     wood = sim.add_material(Material(young=5e6, poisson=0.3, density=700))
    ...     ids = sim.add_particles([[0.5, 0.5, 0.5]], radius=0.01, material=wood)
    ...     sim.step(100)
    """

    def __init__(self, dt: float, gravity: Sequence[float] = (0.0, 0.0, -9.81),
                 domain=((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
                 periodic: Sequence[bool] = (False, False, False), threads: int = 1,
                 skin: Optional[float] = None, max_dt_fraction: float = 0.3,
                 max_speed: float = 100.0, hertz_velocity: float = 2.0,
                 tangential_reduce: bool = False) -> None:
        self._h = None
        self._lock = threading.RLock()
        if not isinstance(tangential_reduce, (bool, np.bool_)):
            raise ValueError(f"tangential_reduce must be True or False, got {tangential_reduce!r}")
        if not isinstance(threads, (int, np.integer)) or isinstance(threads, bool):
            raise ValueError(f"threads must be an integer, got {threads!r}")
        lo, hi = domain_box(domain)
        per = periodic_flags(periodic)
        g = as_vec3(gravity, "gravity")
        out = ffi.new("dem_sim **")
        status = lib.dem_create(as_real(dt, "dt"), double_ptr(g), double_ptr(lo), double_ptr(hi), int_ptr(per),
                                as_int32(threads, "threads"), out)
        if status != lib.DEM_OK:
            raise error_for(status, ffi.string(lib.dem_last_error(ffi.NULL)).decode())
        self._h = out[0]
        self._materials: list[Material] = []
        self._n_meshes = 0
        self._n_belts = 0
        self._n_sinks = 0
        self.last_insertion: Optional[InsertionReport] = None
        self.dt = float(dt)
        self.domain = (lo, hi)
        if skin is not None:
            self._call(lib.dem_set_skin, as_real(skin, "skin"))
        self._call(lib.dem_set_limits, as_real(max_dt_fraction, "max_dt_fraction"),
                   as_real(max_speed, "max_speed"), as_real(hertz_velocity, "hertz_velocity"))
        self._call(lib.dem_set_tangential_reduce, int(bool(tangential_reduce)))

    # ---- lifecycle ---------------------------------------------------------------------
    def close(self) -> None:
        """Frees the core's memory; any later call raises RuntimeError. A call running in
        another thread (a long ``step``) is waited for first."""
        lock = getattr(self, "_lock", None)
        if lock is None:  # __init__ failed before the lock existed
            return
        with lock:
            if self._h is not None:
                status = lib.dem_destroy(self._h)
                if status != lib.DEM_OK:
                    raise DemError(status, ffi.string(lib.dem_last_error(ffi.NULL)).decode())
                self._h = None

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    def _handle(self):
        if self._h is None:
            raise RuntimeError("the simulation is closed")
        return self._h

    def _call(self, fn, *args) -> None:
        with self._lock:
            h = self._handle()
            status = fn(h, *args)
            if status != lib.DEM_OK:
                raise error_for(status, ffi.string(lib.dem_last_error(h)).decode())

    # ---- materials and air -------------------------------------------------------------
    def add_material(self, material: Material) -> int:
        """Adds a material; returns its type id."""
        if not isinstance(material, Material):
            raise ValueError(f"material must be an afrlift.dem.Material, got {type(material).__name__}")
        out = ffi.new("int *")
        model = lib.DEM_ROLLING_CDT if material.rolling_model == "cdt" else lib.DEM_ROLLING_EPSD2
        with self._lock:  # the type id and the list of materials stay in step
            self._call(lib.dem_add_material, material.young, material.poisson, material.density,
                       material.restitution, material.friction, material.rolling_friction,
                       model, material.cohesion, out)
            self._materials.append(material)
        return int(out[0])

    def set_pair(self, type_a: int, type_b: int, restitution: Optional[float] = None,
                 friction: Optional[float] = None, rolling_friction: Optional[float] = None,
                 cohesion: Optional[float] = None) -> None:
        """Overrides pair coefficients of two types (None keeps the mixed value)."""
        values = pair_overrides(restitution, friction, rolling_friction, cohesion)  # checked first
        self._call(lib.dem_set_pair, as_int32(type_a, "type_a"), as_int32(type_b, "type_b"), *values)

    def set_air(self, density: float = 1.2, viscosity: float = 1.8e-5,
                velocity: Sequence[float] = (0.0, 0.0, 0.0), enabled: bool = True) -> None:
        """Drag of air (Schiller-Naumann sphere drag) on every particle."""
        self._call(lib.dem_set_air, int(bool(enabled)), as_real(density, "air density"),
                   as_real(viscosity, "air viscosity"),
                   double_ptr(as_vec3(velocity, "air velocity")))

    # ---- particles -----------------------------------------------------------------------
    def add_particles(self, x, radius, material: int, v=None, omega=None, tag=None) -> np.ndarray:
        """Adds spheres at ``x`` (N, 3) with ``radius`` (scalar or (N,)) of type ``material``
        (scalar or (N,)); optional ``v``, ``omega`` (N, 3) and integer ``tag``. Returns ids."""
        xs = as_rows3(x, "x")
        n = xs.shape[0]
        r = as_per_particle(radius, "radius", n, float)
        if np.any(r <= 0):
            k = int(np.argmax(r <= 0))
            raise ValueError(f"radius[{k}] = {r[k]} is invalid: must be > 0 m")
        t = as_per_particle(material, "material", n, int)
        if np.any((t < 0) | (t >= len(self._materials))):
            k = int(np.argmax((t < 0) | (t >= len(self._materials))))
            raise ValueError(f"material[{k}] = {t[k]} is not a material type: "
                             f"{len(self._materials)} materials are defined")
        vs = None if v is None else as_rows3(v, "v", n)
        ws = None if omega is None else as_rows3(omega, "omega", n)
        tg = None if tag is None else as_per_particle(tag, "tag", n, int)
        ids = np.zeros(n, dtype=np.int64)
        self._call(lib.dem_add_particles, n, double_ptr(xs), double_ptr(r), int_ptr(t), double_ptr(vs),
                   double_ptr(ws), int_ptr(tg), int64_ptr(ids))
        return ids

    def _insertion_report(self, what: str, shortfall: str) -> int:
        req, ins, stopped = ffi.new("int64_t *"), ffi.new("int64_t *"), ffi.new("int *")
        mass, cap = ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_insert_get_report, req, ins, mass, cap, stopped)
        self.last_insertion = InsertionReport(int(req[0]), int(ins[0]), float(mass[0]),
                                              float(cap[0]), bool(stopped[0]))
        self.last_insertion.settle(what, shortfall)
        return self.last_insertion.inserted

    def insert_box(self, lo, hi, radii, fractions, material: int, mass: Optional[float] = None,
                   count: Optional[int] = None, mass_fractions: bool = True, tag: int = 0,
                   seed: int = 0, v=None, shortfall: str = "warn") -> int:
        """Inserts particles by a size distribution at random non-overlapping places in the
        box (lo, hi); returns how many were inserted. A region too full for a size class gives
        that class up after a bounded number of failed particles; if fewer particles were
        placed than asked for, ``shortfall`` says what happens: "warn"
        (``DemInsertionShortfall``), "raise" (``DemInsertionError``) or "ignore". The numbers
        are in ``last_insertion`` (:class:`InsertionReport`) either way."""
        with self._lock:
            args, keep = insertion_arguments(radii, fractions, mass, count, mass_fractions,
                                           material, tag, v, seed, shortfall)
            lo3, hi3 = as_vec3(lo, "lo"), as_vec3(hi, "hi")
            out = ffi.new("int64_t *")
            self._call(lib.dem_insert_box, double_ptr(lo3), double_ptr(hi3), *args, out)
            return self._insertion_report("insert_box", shortfall)

    def insert_mesh(self, mesh: int, radii, fractions, material: int, mass: Optional[float] = None,
                    count: Optional[int] = None, mass_fractions: bool = True, tag: int = 0,
                    seed: int = 0, v=None, shortfall: str = "warn") -> int:
        """As ``insert_box``, inside the closed triangle mesh ``mesh``."""
        with self._lock:
            args, keep = insertion_arguments(radii, fractions, mass, count, mass_fractions,
                                           material, tag, v, seed, shortfall)
            out = ffi.new("int64_t *")
            self._call(lib.dem_insert_mesh, as_int32(mesh, "mesh"), *args, out)
            return self._insertion_report("insert_mesh", shortfall)

    # ---- walls --------------------------------------------------------------------------
    def add_mesh(self, vertices, triangles, material: int, motion=None) -> int:
        """Adds a triangle-mesh wall (vertices (V, 3), triangles (T, 3) vertex indices) of type
        ``material``, static or with a ``Translation``, ``Rotation`` or ``BeltMotion``."""
        vs = as_rows3(vertices, "vertices")
        tri = np.asarray(triangles)
        if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
            raise ValueError(f"triangles must be integers of shape (T, 3), got {tri.dtype} {tri.shape}")
        # checked before the conversion to the core's int32: 2**32 + 2 must not become 2
        bad = (tri < 0) | (tri >= vs.shape[0])
        if bad.any():
            k, c = (int(i) for i in np.argwhere(bad)[0])
            raise ValueError(f"triangles[{k}] refers to vertex {int(tri[k, c])}; allowed "
                             f"0..{vs.shape[0] - 1}")
        tri = np.ascontiguousarray(tri, dtype=np.int32)
        out = ffi.new("int *")
        self._call(lib.dem_add_mesh, vs.shape[0], double_ptr(vs), tri.shape[0], int_ptr(tri),
                   as_int32(material, "material"), out)
        mesh = int(out[0])
        self._n_meshes += 1
        if motion is not None:
            self.set_motion(mesh, motion)
        return mesh

    def add_plane(self, point, normal, material: int) -> int:
        """Adds an infinite static plane wall; particles live on the side ``normal`` points to."""
        out = ffi.new("int *")
        self._call(lib.dem_add_plane, double_ptr(as_vec3(point, "point")), double_ptr(as_vec3(normal, "normal")),
                   as_int32(material, "material"), out)
        self._n_meshes += 1
        return int(out[0])

    def set_motion(self, mesh: int, motion) -> None:
        """Gives a mesh a new motion from its present pose (None: it stops)."""
        if motion is None:
            self._call(lib.dem_mesh_set_static, as_int32(mesh, "mesh"))
        elif isinstance(motion, Translation):
            self._call(lib.dem_mesh_set_translation, as_int32(mesh, "mesh"), double_ptr(motion.velocity))
        elif isinstance(motion, Rotation):
            self._call(lib.dem_mesh_set_rotation, as_int32(mesh, "mesh"), double_ptr(motion.origin),
                       double_ptr(motion.axis), as_real(motion.omega, "Rotation.omega"))
        elif isinstance(motion, BeltMotion):
            self._call(lib.dem_mesh_set_belt, as_int32(mesh, "mesh"),
                       as_int32(motion.belt, "BeltMotion.belt"), as_real(motion.s0, "BeltMotion.s0"))
        else:
            raise ValueError(f"motion must be None, Translation, Rotation or BeltMotion, got "
                             f"{type(motion).__name__}")

    def add_belt(self, path: BeltPath, speed: float, acceleration: float = 1.0) -> int:
        """Adds a belt running along ``path`` at ``speed`` [m/s]; speed changes ramp at
        ``acceleration`` [m/s^2]. Returns the belt id for ``BeltMotion``."""
        if not isinstance(path, BeltPath):
            raise ValueError(f"path must be a BeltPath, got {type(path).__name__}")
        rows = path.rows()
        out = ffi.new("int *")
        origin, u, w = path.axes()
        self._call(lib.dem_add_belt, rows.shape[0], double_ptr(rows), double_ptr(origin), double_ptr(u),
                   double_ptr(w), as_real(speed, "speed"), as_real(acceleration, "acceleration"), out)
        self._n_belts += 1
        return int(out[0])

    def set_belt_speed(self, belt: int, target_speed: float) -> None:
        self._call(lib.dem_belt_set_speed, as_int32(belt, "belt"),
                   as_real(target_speed, "target_speed"))

    def belt_state(self, belt: int) -> tuple[float, float]:
        """(displacement since start [m], current speed [m/s])."""
        d, s, length = ffi.new("double *"), ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_belt_get_state, as_int32(belt, "belt"), d, s, length)
        return float(d[0]), float(s[0])

    def belt_length(self, belt: int) -> float:
        d, s, length = ffi.new("double *"), ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_belt_get_state, as_int32(belt, "belt"), d, s, length)
        return float(length[0])

    def belt_frame_of_mesh(self, mesh: int) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Where the core's belt motion has carried the attachment point of ``mesh`` (a mesh
        with a ``BeltMotion``): its arc length s [m] (not wrapped) and its point, unit tangent
        and in-plane normal, each (3,) (see ``BeltPath.frames``)."""
        s = ffi.new("double *")
        p, t, n = np.zeros(3), np.zeros(3), np.zeros(3)
        self._call(lib.dem_mesh_get_belt_frame, as_int32(mesh, "mesh"), s, double_ptr(p), double_ptr(t),
                   double_ptr(n))
        return float(s[0]), p, t, n

    def mesh_vertices(self, mesh: int) -> np.ndarray:
        """Current vertices (V, 3) of a mesh."""
        nv, nt = ffi.new("int64_t *"), ffi.new("int64_t *")
        with self._lock:  # the count and the copy must see the same mesh
            self._call(lib.dem_mesh_get_counts, as_int32(mesh, "mesh"), nv, nt)
            out = np.zeros((nv[0], 3))
            self._call(lib.dem_mesh_get_vertices, int(mesh), nv[0], double_ptr(out))
        return out

    # ---- sinks ----------------------------------------------------------------------------
    def add_sink(self, lo, hi) -> int:
        """A box that removes particles whose centre enters it, counting their mass per tag."""
        out = ffi.new("int *")
        self._call(lib.dem_add_sink, double_ptr(as_vec3(lo, "lo")), double_ptr(as_vec3(hi, "hi")), out)
        self._n_sinks += 1
        return int(out[0])

    def sink_masses(self, sink: int) -> dict[int, float]:
        """Mass [kg] removed by the sink so far, per particle tag."""
        n = ffi.new("int64_t *")
        with self._lock:  # no step between the count and the copy
            self._call(lib.dem_sink_get_count, as_int32(sink, "sink"), n)
            tags = np.zeros(n[0], dtype=np.int32)
            masses = np.zeros(n[0])
            self._call(lib.dem_sink_get_masses, int(sink), n[0], int_ptr(tags), double_ptr(masses))
        return {int(t): float(m) for t, m in zip(tags, masses)}

    # ---- running and reading ------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advances ``n`` time steps."""
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or not 0 <= n < 2 ** 63:
            raise ValueError(f"n must be a non-negative integer number of steps, got {n!r}")
        self._call(lib.dem_step, int(n))

    def run(self, duration: float) -> None:
        """Advances by ``duration`` seconds (rounded to whole steps)."""
        if not np.isfinite(as_real(duration, "duration")) or duration < 0:
            raise ValueError(f"duration must be >= 0 s, got {duration!r}")
        self.step(int(round(duration / self.dt)))

    def get_natoms(self) -> int:
        out = ffi.new("int64_t *")
        self._call(lib.dem_get_natoms, out)
        return int(out[0])

    def extract_atoms(self) -> dict[str, np.ndarray]:
        """Copies of the particle state: x, v, omega (N, 3); radius, mass (N,); type, tag
        (N,) int32; id (N,) int64. Particles are in the core's (cell-sorted) order."""
        with self._lock:  # no step or insertion between the count and the copy
            n = self.get_natoms()
            a = {k: np.zeros((n, 3)) for k in ("x", "v", "omega")}
            a.update(radius=np.zeros(n), mass=np.zeros(n), type=np.zeros(n, dtype=np.int32),
                     id=np.zeros(n, dtype=np.int64), tag=np.zeros(n, dtype=np.int32))
            self._call(lib.dem_get_atoms, n, double_ptr(a["x"]), double_ptr(a["v"]), double_ptr(a["omega"]),
                       double_ptr(a["radius"]), double_ptr(a["mass"]), int_ptr(a["type"]), int64_ptr(a["id"]),
                       int_ptr(a["tag"]))
        return a

    def extract_variable(self, name: str) -> float:
        """A global quantity: time, steps, dt, natoms, neighbor_builds, pairs, skin, ke,
        ke_trans, ke_rot, mass."""
        out = ffi.new("double *")
        self._call(lib.dem_get_variable, str(name).encode(), out)
        return float(out[0])

    @property
    def time(self) -> float:
        return self.extract_variable("time")

    def timestep_limits(self) -> dict[str, float]:
        """Rayleigh and Hertz time [s] of the smallest particle present (inf if none)."""
        r, h = ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_timestep_limits, r, h)
        return {"rayleigh": float(r[0]), "hertz": float(h[0])}

    def write_vtk(self, prefix: Union[str, os.PathLike], fmt: str = "vtp") -> tuple[str, str]:
        """Writes ``<prefix>_particles.<fmt>`` and ``<prefix>_meshes.<fmt>``: VTK XML, binary,
        with the simulated time as the field ``TimeValue``. ``fmt`` 'vtp' (PolyData, ParaView's
        choice for particles) or 'vtu' (UnstructuredGrid, for readers of grids only, as meshio).
        A time series with a ``.pvd`` collection: :class:`afrlift.dem.VtkSeries`."""
        if fmt not in ("vtp", "vtu"):
            raise ValueError(f"write_vtk fmt = {fmt!r}; allowed: 'vtp', 'vtu'")
        prefix = os.fspath(prefix)
        parts, meshes = f"{prefix}_particles.{fmt}", f"{prefix}_meshes.{fmt}"
        os.makedirs(os.path.dirname(os.path.abspath(parts)), exist_ok=True)
        self._call(lib.dem_write_vtk, parts.encode(), meshes.encode())
        return parts, meshes
