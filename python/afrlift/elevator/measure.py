"""One measurement at one belt speed (article Section 2.2.1): simulate, account, take frames.

``head`` mode (default): every measured bucket enters ``head_entry`` below the pulley centre
already filled with fill = min(capacity, m_dot * pitch / v) from a settled fill (cached);
``full`` mode: the buckets are filled at the boot by the feed and ride the whole elevator.
Either way m_i is what a bucket holds as it passes the head entry, and its material is
followed to the chute (m_o), back down the casing (fall-back) or to the hood.
"""
from __future__ import annotations

import math
import pathlib
import time as _time
from dataclasses import dataclass

import numpy as np

from afrlift.elevator import geometry as geo
from afrlift.elevator import theory
from afrlift.elevator.fill import cached_fill
from afrlift.elevator.frames import WindowFrame
from afrlift.elevator.record import RunRecord
from afrlift.elevator.request import MeasurementRequest
from afrlift.elevator.scene import build_scene, domain, entry_arc_length, time_step
from afrlift.elevator.scene_config import SceneConfig
from afrlift.elevator.tracking import FateTracker


def mass_flow_simulated(req: MeasurementRequest) -> float:
    """Feed mass flow [kg/s] into the simulated width (the slice's share of the full width)."""
    sc = req.scene
    full = req.infeed.mass_flow(sc.feed_opening * sc.bucket_width, req.material.bulk_density)
    return full * sc.width / sc.bucket_width


def fill_mass(req: MeasurementRequest) -> float:
    """Requested mass per bucket [kg]: min(capacity * bulk density, m_dot * pitch / v)."""
    sc = req.scene
    cap = geo.BucketProfile.from_scene(sc).capacity(sc.width) * req.material.bulk_density
    return min(cap, mass_flow_simulated(req) * sc.pitch / req.speed)


def waiting_time(scene: SceneConfig, v_from: float, v_to: float) -> float:
    """Dynamic waiting time [s] after a speed change v_from -> v_to: the ramp at the belt's
    acceleration, then the ride of a bucket filled at v_to from the feed to the head."""
    ramp = abs(v_to - v_from) / scene.acceleration
    ride = (scene.straight_length - scene.feed_height) / v_to
    return ramp + ride


def neighbour_skin(scene: SceneConfig, psd, run) -> float:
    """Neighbour-list skin [m]: ``run.skin_fraction`` of the smallest radius, capped so the
    periodic slice stays twice the largest contact reach (the core's condition)."""
    skin = min(run.skin_fraction * min(psd.radii), scene.max_skin(max(psd.radii)))
    return max(skin, 0.1 * min(psd.radii))


def _frame(atoms: dict, window, material: str, bucket: int, phase: float, t: float) -> WindowFrame:
    x = atoms["x"]
    m = ((x[:, 0] >= window.x_min) & (x[:, 0] <= window.x_max)
         & (x[:, 2] >= window.z_min) & (x[:, 2] <= window.z_max))
    u, w = window.to_window(x[m, 0], x[m, 2])
    return WindowFrame(u=u, w=w, depth=x[m, 1].copy(), radius=atoms["radius"][m].copy(),
                       vu=atoms["v"][m, 0].copy(), vw=atoms["v"][m, 2].copy(), material=material,
                       bucket=bucket, phase=float(phase), time=float(t))


def run_measurement(req: MeasurementRequest, cache_dir=None, vtk_prefix=None,
                    vtk_interval: float = 0.02) -> RunRecord:
    """Simulate one measurement and return its :class:`RunRecord` (not stored).

    ``cache_dir``: where settled fills are cached (default: a ``fills`` folder in the
    current directory). ``vtk_prefix``: if given, write a VTK time series every
    ``vtk_interval`` s of simulated time (``<prefix>_NNNNN_{particles,meshes}.vtp`` and the
    collections ``<prefix>_{particles,meshes}.pvd`` with the simulated times).
    """
    from afrlift.dem import Simulation

    t_wall = _time.perf_counter()
    sc, psd, run = req.scene, req.psd, req.dem
    cache_dir = pathlib.Path(cache_dir) if cache_dir is not None else pathlib.Path("fills")
    dt = time_step(req.material, psd, run.dt_fraction)
    extra = _request_figures(req, dt)
    fills = _head_fills(req, cache_dir, dt, extra)
    with Simulation(dt=dt, gravity=(0, 0, -theory.G), domain=domain(sc, psd),
                    periodic=(False, sc.slice, False), threads=run.threads,
                    skin=neighbour_skin(sc, psd, run)) as sim:
        scene = build_scene(sim, sc, req.material, psd, req.speed)
        discharge = _Discharge(sim, scene, req, fills, _schedule(scene, req), dt,
                               vtk_prefix, vtk_interval)
        discharge.run()
        per = discharge.tracker.per_bucket()
        if sc.mode == "head":
            extra["sink_check"] = _sink_check(sim, scene, discharge.tracker, sc.buckets_measured)
        sim_time = float(sim.time)
    extra["residual_mass"] = per["residual"].tolist()
    release = discharge.release.values()
    extra["release_angle_deg"] = [r[0] for r in release]
    extra["half_release_angle_deg"] = [r[1] for r in release]
    extra["lip_release_angle_deg"] = [r[2] for r in release]
    return RunRecord(speed=float(req.speed), inlet_mass=per["inlet"], outlet_mass=per["outlet"],
                     fallback_mass=per["fallback"], hood_mass=per["hood"], frames=discharge.frames,
                     window=discharge.window, config=req.to_dict(), key=req.key(),
                     sim_time=sim_time, wall_seconds=_time.perf_counter() - t_wall,
                     particle_steps=discharge.psteps, extra=extra)


def _request_figures(req: MeasurementRequest, dt: float) -> dict:
    """What the request alone says about the measurement (the record's ``extra`` to start)."""
    sc, v = req.scene, req.speed
    return {"dt": dt, "pole_distance": theory.pole_distance(v, sc.pulley_radius),
            "regime": theory.discharge_regime(v, sc.pulley_radius, sc.bucket_projection),
            "capacity_litres": geo.BucketProfile.from_scene(sc).capacity_litres(sc.width),
            "mass_flow_kg_s": mass_flow_simulated(req), "requested_fill_kg": fill_mass(req),
            "waiting_time_from_rest_s": waiting_time(sc, 0.0, v), "mode": sc.mode}


def _head_fills(req: MeasurementRequest, cache_dir: pathlib.Path, dt: float, extra: dict) -> list:
    """Head mode: one settled fill per measured bucket (seeded, cached); none in full mode."""
    sc = req.scene
    if sc.mode != "head":
        return []
    fills = [cached_fill(cache_dir, sc, req.material, req.psd, fill_mass(req),
                         req.seed * 1000 + i, dt, req.dem.threads)[0]
             for i in range(sc.buckets_measured)]
    extra["fill_particles"] = [len(f) for f in fills]
    return fills


@dataclass(frozen=True)
class _Schedule:
    """Which bucket meshes are measured, and the timed events of the measurement."""

    measured: list[int]
    events: list[tuple[float, int, str, int, float]]
    """(time, order, kind, bucket, phase), sorted: "enter" at the head entry, "frame" at each
    phase of the discharge."""
    t_end: float


def _schedule(scene, req: MeasurementRequest) -> _Schedule:
    """When each measured bucket passes the head entry and the discharge phases of its frames,
    and when the measurement ends at the latest (its last bucket's flight, or ``max_time``)."""
    sc, run, v = req.scene, req.dem, req.speed
    s_entry = entry_arc_length(sc)
    low = sc.straight_length
    s_fb = low + math.pi * sc.pulley_radius / 2 - sc.lip_height + sc.bucket_depth
    if sc.mode == "head":
        measured = list(range(sc.buckets_measured))
    else:
        k_min = int(math.ceil((s_entry - sc.feed_height + sc.pitch) / sc.pitch)) + 1
        measured = list(range(k_min, k_min + sc.buckets_measured))
    t_entry = [((s_entry - scene.bucket_s0[k]) % scene.path.length) / v for k in measured]
    events: list[tuple[float, int, str, int, float]] = []
    for i in range(len(measured)):
        events.append((t_entry[i], 0, "enter", i, 0.0))
        for j in range(run.frames_per_bucket):
            ph = (j + 0.5) / run.frames_per_bucket
            th = math.radians(run.discharge_start + ph * (run.discharge_end - run.discharge_start))
            s_th = low + (th + math.pi / 2) * sc.pulley_radius
            events.append((t_entry[i] + (s_th - s_entry) / v, 2, "frame", i, ph))
    t_end = min(run.max_time, t_entry[-1] + (s_fb - s_entry) / v + run.flight_margin)
    events.sort()
    return _Schedule(measured, events, t_end)


class _Discharge:
    """The stepping of one measurement: the events as they fall due (a bucket entering the
    head, a frame), the feed in full mode, and after each step the fates of the measured
    particles and the buckets' release angles; ends when every fate is known (or enough)."""

    def __init__(self, sim, scene, req: MeasurementRequest, fills: list, schedule: _Schedule,
                 dt: float, vtk_prefix, vtk_interval: float) -> None:
        from afrlift.dem import VtkSeries

        self.sim, self.scene, self.req, self.fills, self.plan, self.dt = (
            sim, scene, req, fills, schedule, dt)
        sc, run = req.scene, req.dem
        self.window = geo.window_geometry(sc)
        self.tracker = FateTracker(scene.layout, sc.buckets_measured, sc.fallback_level)
        self.release = {i: [math.nan, math.nan, math.nan] for i in range(sc.buckets_measured)}
        self.frames: list[WindowFrame] = []
        self.psteps = 0.0
        self.fed: dict[int, float] = {}
        self.feed_next = 0.0
        self.probe = max(1, int(round(run.probe_interval / dt)))
        self.vtk_every = max(1, int(round(vtk_interval / dt))) if vtk_prefix else 0
        self.vtk_series = VtkSeries(vtk_prefix) if vtk_prefix else None
        self.vtk_k = 0
        self.ev = 0          # next event
        self.entered = 0     # buckets entered so far

    def run(self) -> None:
        sim, dt, sc = self.sim, self.dt, self.req.scene
        while sim.time < self.plan.t_end - 0.5 * dt:
            self._due_events()
            # full mode feed: batches into each bucket as its mouth passes the feed
            if sc.mode == "full" and sim.time >= self.feed_next - 0.5 * dt:
                self.feed_next = sim.time + self.req.dem.feed_interval
                _feed(sim, self.scene, self.req, self.fed, dt)
            self._step()
            if self.entered == sc.buckets_measured and self.ev >= len(self.plan.events) and (
                    self.tracker.n_open == 0
                    or self.tracker.resolved_share >= self.req.dem.resolved_fraction):
                break

    def _due_events(self) -> None:
        events, sim = self.plan.events, self.sim
        while self.ev < len(events) and events[self.ev][0] <= sim.time + 0.5 * self.dt:
            _, _, kind, i, ph = events[self.ev]
            self.ev += 1
            if kind == "enter" and self.req.scene.mode == "head":
                self._enter_filled(i)
            elif kind == "enter":
                self._weigh_at_entry(i)
            elif kind == "frame":
                self.frames.append(_frame(sim.extract_atoms(), self.window,
                                          self.req.material.name, i, ph, sim.time))

    def _enter_filled(self, i: int) -> None:
        """Head mode: measured bucket i enters with its settled fill, moving with the belt."""
        sim, scene = self.sim, self.scene
        p, t, n = scene.bucket_anchor(self.plan.measured[i])
        fill = self.fills[i]
        y = fill.y.copy()
        xx, zz = geo.local_to_world(fill.a, fill.n, p, t, n)
        x3 = np.column_stack([xx, y, zz])
        _, speed_now = sim.belt_state(scene.belt)
        vel = np.tile([speed_now * t[0], 0.0, speed_now * t[1]], (len(fill), 1))
        ids = sim.add_particles(x3, fill.radius, material=scene.particle_type, v=vel, tag=i + 1)
        self.tracker.assign(ids, i, fill.mass, x3)
        self.entered += 1

    def _weigh_at_entry(self, i: int) -> None:
        """Full mode: what measured bucket i holds as it passes the head entry is its m_i."""
        at = self.sim.extract_atoms()
        p, t, n = self.scene.bucket_anchor(self.plan.measured[i])
        a, nn = geo.world_to_local(at["x"][:, 0], at["x"][:, 2], p, t, n)
        inside = self.scene.profile.contains(a, nn, margin=-0.5 * at["radius"])
        inside &= (at["x"][:, 1] >= -1) & (at["x"][:, 1] <= self.req.scene.width + 1)
        self.tracker.assign(at["id"][inside], i, at["mass"][inside], at["x"][inside])
        self.entered += 1

    def _step(self) -> None:
        """Step to the next event (at most one probe interval), then observe the particles."""
        sim, dt, events = self.sim, self.dt, self.plan.events
        n_next = min(e[0] for e in events[self.ev:]) if self.ev < len(events) else self.plan.t_end
        if self.req.scene.mode == "full":
            n_next = min(n_next, self.feed_next)
        n_steps = max(1, min(self.probe, int(round((n_next - sim.time) / dt))))
        natoms = sim.get_natoms()
        sim.step(n_steps)
        self.psteps += natoms * n_steps
        if self.vtk_every and int(round(sim.time / dt)) // self.vtk_every > self.vtk_k:
            self.vtk_k = int(round(sim.time / dt)) // self.vtk_every
            self.vtk_series.write(sim, self.vtk_k)
        atoms = sim.extract_atoms()
        self.tracker.observe(atoms, sim.time)
        _release_angles(self.scene, self.plan.measured, self.tracker, atoms, self.release,
                        self.scene.profile)


def _sink_check(sim, scene, tracker: FateTracker, n_meas: int) -> dict:
    """Head mode: the sinks' masses per tag, and the chute-bound mass still in flight."""
    at = sim.extract_atoms()
    still = np.isin(tracker.ids, at["id"]) & (tracker.fate == 1)
    pending = np.bincount(tracker.bucket[still], weights=tracker.mass[still], minlength=n_meas)
    return {"chute_pending": {str(i + 1): float(pending[i]) for i in range(n_meas)},
            "chute": {str(k): float(m) for k, m in sim.sink_masses(scene.chute_sink).items()},
            "fallback": {str(k): float(m) for k, m in sim.sink_masses(scene.fallback_sink).items()}}


def _release_angles(scene, measured, tracker, atoms, release, prof) -> None:
    """Record, per bucket, the bucket angle [deg] when 2 % and 50 % of its mass have left it,
    and when the first particle has crossed the lip (its centre more than one radius farther
    out from the belt than the lip, the bucket's outermost point)."""
    if tracker.ids.size == 0:
        return
    order = np.argsort(atoms["id"])
    sid = atoms["id"][order]
    for i, rel in release.items():
        if not (math.isnan(rel[1]) or math.isnan(rel[2])):
            continue
        sel = tracker.bucket == i
        if not sel.any():
            continue
        ids, mass = tracker.ids[sel], tracker.mass[sel]
        pos = np.minimum(np.searchsorted(sid, ids), max(sid.size - 1, 0))
        present = sid[pos] == ids if sid.size else np.zeros(ids.size, bool)
        x = atoms["x"][order[pos[present]]]
        r = atoms["radius"][order[pos[present]]]
        p, t, n = scene.bucket_anchor(measured[i])
        a, nn = geo.world_to_local(x[:, 0], x[:, 2], p, t, n)
        held = mass[present][prof.contains(a, nn, margin=-(r + 0.01))].sum()
        left = 1.0 - held / mass.sum()
        ang = math.degrees(math.atan2(p[0], p[1]))
        if math.isnan(rel[2]) and np.any(nn > prof.projection + r):
            rel[2] = ang
        if math.isnan(rel[0]) and left >= 0.02:
            rel[0] = ang
        if math.isnan(rel[1]) and left >= 0.5:
            rel[1] = ang


def _feed(sim, scene, req: MeasurementRequest, fed: dict, dt: float) -> None:
    """Full mode: pour feed into the mouth of each bucket passing the feed level, up to
    m_dot * pitch / v per bucket (what the feed delivers while one bucket passes)."""
    sc = req.scene
    target = fill_mass(req)
    z_feed = -sc.straight_length + sc.feed_height
    prof = scene.profile
    for k in range(len(scene.bucket_meshes)):
        p, t, n = scene.bucket_anchor(k)
        if t[1] < 0.99:  # only buckets on the up-leg
            continue
        z_top = p[1] + prof.depth / 2
        if not (z_feed - 0.5 * sc.pitch <= z_top <= z_feed):
            continue
        have = fed.get(k, 0.0)
        if have >= target * 0.999:
            continue
        x_in, x_out = -sc.pulley_radius - 0.004, -sc.pulley_radius - prof.projection + 0.004
        h = min(sc.pitch - prof.depth - 0.01, 0.12)
        ylo, yhi = (0.0, sc.width) if sc.slice else (0.004, sc.width - 0.004)
        _, speed = sim.belt_state(scene.belt)
        before = sim.get_natoms()
        sim.insert_box((x_out, ylo, z_top + 0.004), (x_in, yhi, z_top + h),
                       radii=list(req.psd.radii), fractions=list(req.psd.fractions),
                       material=scene.particle_type, mass=target - have,
                       mass_fractions=(req.psd.basis == "mass"), tag=0,
                       seed=req.seed * 1000 + k + int(sim.time * 1000), v=(0.0, 0.0, speed),
                       shortfall="ignore")   # the feed tops a bucket up in batches: a full box is expected
        at = sim.extract_atoms()
        added = at["mass"][np.argsort(at["id"])][before:].sum() if sim.get_natoms() > before else 0.0
        fed[k] = have + float(added)
