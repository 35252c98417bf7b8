"""The Python face of the DEM core, shaped like LIGGGHTS' Python API where it makes sense
(``step(n)``, ``extract_atoms()``, ``get_natoms()``, ``extract_variable(name)``).

Every array crossing the boundary is checked here (shape, dtype, finiteness) and copied into a
contiguous buffer; the core checks values again and answers with a status code, which becomes
an exception carrying the core's message. Nothing the core owns is ever exposed.
"""
from __future__ import annotations

import os
from typing import Optional, Sequence, Union

import numpy as np

from afrlift.dem._library import ffi, lib
from afrlift.dem.materials import Material
from afrlift.dem.motion import BeltMotion, BeltPath, Rotation, Translation


class DemError(RuntimeError):
    """The DEM core refused a call or stopped a run; ``code`` is the core's status."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code

    def __reduce__(self):  # so the error survives a process pool with its message
        return type(self), (self.code, str(self))


class DemArgumentError(DemError, ValueError):
    """The core rejected an argument (status DEM_ERR_ARGUMENT)."""


class DemBlowUpError(DemError):
    """The run blew up (NaN, runaway speed) or lost a particle out of the domain."""


_ERRORS = {lib.DEM_ERR_ARGUMENT: DemArgumentError, lib.DEM_ERR_BLOWUP: DemBlowUpError,
           lib.DEM_ERR_LOST: DemBlowUpError}


def _vec3(value, name: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"{name} must have 3 components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return np.ascontiguousarray(a)


def _rows3(value, name: str, n: Optional[int] = None) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.shape[0] == 3 and n in (None, 1):
        a = a.reshape(1, 3)
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        want = f"({n}, 3)" if n is not None else "(N, 3)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.argwhere(~np.isfinite(a))[0][0])
        raise ValueError(f"{name}[{bad}] is not finite: {a[bad].tolist()}")
    return np.ascontiguousarray(a)


def _per_particle(value, name: str, n: int, dtype) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim == 0:
        a = np.full(n, a)
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {a.shape}")
    if dtype is float:
        a = a.astype(float)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite")
    else:
        if not np.issubdtype(a.dtype, np.integer):
            raise ValueError(f"{name} must be integers, got dtype {a.dtype}")
        if np.any(a > np.iinfo(np.int32).max) or np.any(a < np.iinfo(np.int32).min):
            raise ValueError(f"{name} must fit in 32-bit integers")
        a = a.astype(np.int32)
    return np.ascontiguousarray(a)


# ffi.from_buffer keeps the array alive for as long as the pointer is used, so a temporary
# array passed straight into a call cannot be freed under the core's feet.
def _dptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("double[]", np.ascontiguousarray(a, dtype=np.float64))


def _iptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("int[]", np.ascontiguousarray(a, dtype=np.int32))


def _lptr(a: Optional[np.ndarray]):
    return ffi.NULL if a is None else ffi.from_buffer("int64_t[]", np.ascontiguousarray(a, dtype=np.int64))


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
                 max_speed: float = 100.0, hertz_velocity: float = 2.0) -> None:
        self._h = None
        if not isinstance(threads, (int, np.integer)) or isinstance(threads, bool):
            raise ValueError(f"threads must be an integer, got {threads!r}")
        try:
            lo, hi = domain
        except (TypeError, ValueError):
            raise ValueError(f"domain must be a pair (lo, hi) of 3-vectors, got {domain!r}") from None
        lo, hi = _vec3(lo, "domain lo"), _vec3(hi, "domain hi")
        per = np.ascontiguousarray([int(bool(p)) for p in periodic], dtype=np.int32)
        if per.shape != (3,):
            raise ValueError(f"periodic must have 3 entries, got {periodic!r}")
        g = _vec3(gravity, "gravity")
        out = ffi.new("dem_sim **")
        status = lib.dem_create(float(dt), _dptr(g), _dptr(lo), _dptr(hi), _iptr(per),
                                int(threads), out)
        if status != lib.DEM_OK:
            raise _ERRORS.get(status, DemError)(status, ffi.string(lib.dem_last_error(ffi.NULL)).decode())
        self._h = out[0]
        self._materials: list[Material] = []
        self._n_meshes = 0
        self._n_belts = 0
        self._n_sinks = 0
        self.dt = float(dt)
        self.domain = (lo, hi)
        if skin is not None:
            self._call(lib.dem_set_skin, float(skin))
        self._call(lib.dem_set_limits, float(max_dt_fraction), float(max_speed), float(hertz_velocity))

    # ---- lifecycle ---------------------------------------------------------------------
    def close(self) -> None:
        """Frees the core's memory; any later call raises RuntimeError."""
        if self._h is not None:
            lib.dem_destroy(self._h)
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
        h = self._handle()
        status = fn(h, *args)
        if status != lib.DEM_OK:
            raise _ERRORS.get(status, DemError)(status, ffi.string(lib.dem_last_error(h)).decode())

    # ---- materials and air -------------------------------------------------------------
    def add_material(self, material: Material) -> int:
        """Adds a material; returns its type id."""
        if not isinstance(material, Material):
            raise ValueError(f"material must be an afrlift.dem.Material, got {type(material).__name__}")
        out = ffi.new("int *")
        model = lib.DEM_ROLLING_CDT if material.rolling_model == "cdt" else lib.DEM_ROLLING_EPSD2
        self._call(lib.dem_add_material, material.young, material.poisson, material.density,
                   material.restitution, material.friction, material.rolling_friction, model,
                   material.cohesion, out)
        self._materials.append(material)
        return int(out[0])

    def set_pair(self, type_a: int, type_b: int, restitution: Optional[float] = None,
                 friction: Optional[float] = None, rolling_friction: Optional[float] = None,
                 cohesion: Optional[float] = None) -> None:
        """Overrides pair coefficients of two types (None keeps the mixed value)."""
        checks = {"restitution": (restitution, lambda v: 0 < v <= 1, "in (0, 1]"),
                  "friction": (friction, lambda v: v >= 0, ">= 0"),
                  "rolling_friction": (rolling_friction, lambda v: v >= 0, ">= 0"),
                  "cohesion": (cohesion, lambda v: v >= 0, ">= 0")}
        for name, (value, ok, allowed) in checks.items():
            if value is not None and (not np.isfinite(value) or not ok(value)):
                raise ValueError(f"set_pair {name} = {value!r} is invalid: must be {allowed}")
        keep = lambda v: -1.0 if v is None else float(v)  # noqa: E731
        self._call(lib.dem_set_pair, int(type_a), int(type_b), keep(restitution), keep(friction),
                   keep(rolling_friction), keep(cohesion))

    def set_air(self, density: float = 1.2, viscosity: float = 1.8e-5,
                velocity: Sequence[float] = (0.0, 0.0, 0.0), enabled: bool = True) -> None:
        """Drag of air (Schiller-Naumann sphere drag) on every particle."""
        self._call(lib.dem_set_air, int(bool(enabled)), float(density), float(viscosity),
                   _dptr(_vec3(velocity, "air velocity")))

    # ---- particles -----------------------------------------------------------------------
    def add_particles(self, x, radius, material: int, v=None, omega=None, tag=None) -> np.ndarray:
        """Adds spheres at ``x`` (N, 3) with ``radius`` (scalar or (N,)) of type ``material``
        (scalar or (N,)); optional ``v``, ``omega`` (N, 3) and integer ``tag``. Returns ids."""
        xs = _rows3(x, "x")
        n = xs.shape[0]
        r = _per_particle(radius, "radius", n, float)
        if np.any(r <= 0):
            k = int(np.argmax(r <= 0))
            raise ValueError(f"radius[{k}] = {r[k]} is invalid: must be > 0 m")
        t = _per_particle(material, "material", n, int)
        if np.any((t < 0) | (t >= len(self._materials))):
            k = int(np.argmax((t < 0) | (t >= len(self._materials))))
            raise ValueError(f"material[{k}] = {t[k]} is not a material type: "
                             f"{len(self._materials)} materials are defined")
        vs = None if v is None else _rows3(v, "v", n)
        ws = None if omega is None else _rows3(omega, "omega", n)
        tg = None if tag is None else _per_particle(tag, "tag", n, int)
        ids = np.zeros(n, dtype=np.int64)
        self._call(lib.dem_add_particles, n, _dptr(xs), _dptr(r), _iptr(t), _dptr(vs),
                   _dptr(ws), _iptr(tg), _lptr(ids))
        return ids

    def _insert_args(self, radii, fractions, mass, count, mass_fractions, material, tag, v, seed):
        radii = np.ascontiguousarray(np.atleast_1d(np.asarray(radii, dtype=float)))
        fractions = np.ascontiguousarray(np.atleast_1d(np.asarray(fractions, dtype=float)))
        if radii.shape != fractions.shape or radii.ndim != 1:
            raise ValueError(f"radii and fractions must be 1-D of equal length, got {radii.shape} "
                             f"and {fractions.shape}")
        if (mass is None) == (count is None):
            raise ValueError("give exactly one of mass [kg] or count")
        vel = None if v is None else _vec3(v, "v")
        return (len(radii), _dptr(radii), _dptr(fractions), int(bool(mass_fractions)),
                float(mass or 0.0), int(count or 0), int(material), int(tag), _dptr(vel),
                int(seed)), (radii, fractions, vel)

    def insert_box(self, lo, hi, radii, fractions, material: int, mass: Optional[float] = None,
                   count: Optional[int] = None, mass_fractions: bool = True, tag: int = 0,
                   seed: int = 0, v=None) -> int:
        """Inserts particles by a size distribution at random non-overlapping places in the
        box (lo, hi); returns how many were inserted (fewer if the box is full)."""
        args, keep = self._insert_args(radii, fractions, mass, count, mass_fractions, material,
                                       tag, v, seed)
        lo3, hi3 = _vec3(lo, "lo"), _vec3(hi, "hi")
        out = ffi.new("int64_t *")
        self._call(lib.dem_insert_box, _dptr(lo3), _dptr(hi3), *args, out)
        return int(out[0])

    def insert_mesh(self, mesh: int, radii, fractions, material: int, mass: Optional[float] = None,
                    count: Optional[int] = None, mass_fractions: bool = True, tag: int = 0,
                    seed: int = 0, v=None) -> int:
        """As ``insert_box``, inside the closed triangle mesh ``mesh``."""
        args, keep = self._insert_args(radii, fractions, mass, count, mass_fractions, material,
                                       tag, v, seed)
        out = ffi.new("int64_t *")
        self._call(lib.dem_insert_mesh, int(mesh), *args, out)
        return int(out[0])

    # ---- walls --------------------------------------------------------------------------
    def add_mesh(self, vertices, triangles, material: int, motion=None) -> int:
        """Adds a triangle-mesh wall (vertices (V, 3), triangles (T, 3) vertex indices) of type
        ``material``, static or with a ``Translation``, ``Rotation`` or ``BeltMotion``."""
        vs = _rows3(vertices, "vertices")
        tri = np.asarray(triangles)
        if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
            raise ValueError(f"triangles must be integers of shape (T, 3), got {tri.dtype} {tri.shape}")
        tri = np.ascontiguousarray(tri, dtype=np.int32)
        out = ffi.new("int *")
        self._call(lib.dem_add_mesh, vs.shape[0], _dptr(vs), tri.shape[0], _iptr(tri),
                   int(material), out)
        mesh = int(out[0])
        self._n_meshes += 1
        if motion is not None:
            self.set_motion(mesh, motion)
        return mesh

    def add_plane(self, point, normal, material: int) -> int:
        """Adds an infinite static plane wall; particles live on the side ``normal`` points to."""
        out = ffi.new("int *")
        self._call(lib.dem_add_plane, _dptr(_vec3(point, "point")), _dptr(_vec3(normal, "normal")),
                   int(material), out)
        self._n_meshes += 1
        return int(out[0])

    def set_motion(self, mesh: int, motion) -> None:
        """Gives a mesh a new motion from its present pose (None: it stops)."""
        if motion is None:
            self._call(lib.dem_mesh_set_static, int(mesh))
        elif isinstance(motion, Translation):
            self._call(lib.dem_mesh_set_translation, int(mesh), _dptr(motion.velocity))
        elif isinstance(motion, Rotation):
            self._call(lib.dem_mesh_set_rotation, int(mesh), _dptr(motion.origin),
                       _dptr(motion.axis), float(motion.omega))
        elif isinstance(motion, BeltMotion):
            self._call(lib.dem_mesh_set_belt, int(mesh), int(motion.belt), float(motion.s0))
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
        origin, u, w = (_vec3(path.origin, "origin"), _vec3(path.u_axis, "u_axis"),
                        _vec3(path.w_axis, "w_axis"))
        self._call(lib.dem_add_belt, rows.shape[0], _dptr(rows), _dptr(origin), _dptr(u),
                   _dptr(w), float(speed), float(acceleration), out)
        self._n_belts += 1
        return int(out[0])

    def set_belt_speed(self, belt: int, target_speed: float) -> None:
        self._call(lib.dem_belt_set_speed, int(belt), float(target_speed))

    def belt_state(self, belt: int) -> tuple[float, float]:
        """(displacement since start [m], current speed [m/s])."""
        d, s, length = ffi.new("double *"), ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_belt_get_state, int(belt), d, s, length)
        return float(d[0]), float(s[0])

    def belt_length(self, belt: int) -> float:
        d, s, length = ffi.new("double *"), ffi.new("double *"), ffi.new("double *")
        self._call(lib.dem_belt_get_state, int(belt), d, s, length)
        return float(length[0])

    def mesh_vertices(self, mesh: int) -> np.ndarray:
        """Current vertices (V, 3) of a mesh."""
        nv, nt = ffi.new("int64_t *"), ffi.new("int64_t *")
        self._call(lib.dem_mesh_get_counts, int(mesh), nv, nt)
        out = np.zeros((nv[0], 3))
        self._call(lib.dem_mesh_get_vertices, int(mesh), nv[0], _dptr(out))
        return out

    # ---- sinks ----------------------------------------------------------------------------
    def add_sink(self, lo, hi) -> int:
        """A box that removes particles whose centre enters it, counting their mass per tag."""
        out = ffi.new("int *")
        self._call(lib.dem_add_sink, _dptr(_vec3(lo, "lo")), _dptr(_vec3(hi, "hi")), out)
        self._n_sinks += 1
        return int(out[0])

    def sink_masses(self, sink: int) -> dict[int, float]:
        """Mass [kg] removed by the sink so far, per particle tag."""
        n = ffi.new("int64_t *")
        self._call(lib.dem_sink_get_count, int(sink), n)
        tags = np.zeros(n[0], dtype=np.int32)
        masses = np.zeros(n[0])
        self._call(lib.dem_sink_get_masses, int(sink), n[0], _iptr(tags), _dptr(masses))
        return {int(t): float(m) for t, m in zip(tags, masses)}

    # ---- running and reading ------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advances ``n`` time steps."""
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 0:
            raise ValueError(f"n must be a non-negative integer number of steps, got {n!r}")
        self._call(lib.dem_step, int(n))

    def run(self, duration: float) -> None:
        """Advances by ``duration`` seconds (rounded to whole steps)."""
        if not np.isfinite(duration) or duration < 0:
            raise ValueError(f"duration must be >= 0 s, got {duration!r}")
        self.step(int(round(duration / self.dt)))

    def get_natoms(self) -> int:
        out = ffi.new("int64_t *")
        self._call(lib.dem_get_natoms, out)
        return int(out[0])

    def extract_atoms(self) -> dict[str, np.ndarray]:
        """Copies of the particle state: x, v, omega (N, 3); radius, mass (N,); type, tag
        (N,) int32; id (N,) int64. Particles are in the core's (cell-sorted) order."""
        n = self.get_natoms()
        a = {k: np.zeros((n, 3)) for k in ("x", "v", "omega")}
        a.update(radius=np.zeros(n), mass=np.zeros(n), type=np.zeros(n, dtype=np.int32),
                 id=np.zeros(n, dtype=np.int64), tag=np.zeros(n, dtype=np.int32))
        self._call(lib.dem_get_atoms, n, _dptr(a["x"]), _dptr(a["v"]), _dptr(a["omega"]),
                   _dptr(a["radius"]), _dptr(a["mass"]), _iptr(a["type"]), _lptr(a["id"]),
                   _iptr(a["tag"]))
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
