"""The elevator head in the DEM: a released particle flies the analytic parabola; a record is
reproducible and its masses balance. Skipped when the DEM core is not built."""
import dataclasses
import math

import numpy as np
import pytest

dem = pytest.importorskip("afrlift.dem")

from afrlift.elevator import PSD, DemNumerics, MaterialConfig, MeasurementRequest, SceneConfig  # noqa: E402
from afrlift.elevator import geometry as geo  # noqa: E402
from afrlift.elevator.measure import run_measurement  # noqa: E402
from afrlift.elevator.scene import build_scene, domain, time_step  # noqa: E402
from afrlift.elevator.theory import free_flight  # noqa: E402


def test_particle_released_from_a_bucket_follows_the_parabola_within_1mm():
    sc = SceneConfig(air_density=0.0)
    mat, psd = MaterialConfig(), PSD()
    dt = time_step(mat, psd, 0.12)
    lo, hi = domain(sc, psd)
    with dem.Simulation(dt=dt, domain=(lo, hi), periodic=(False, True, False)) as sim:
        s = build_scene(sim, sc, mat, psd, speed=1.0)
        p, t, n = s.bucket_anchor(0)
        b, c, lip, top = s.profile.corners
        r = 0.015
        x, z = geo.local_to_world(b[0] + r + 0.001, r + 0.001, p, t, n)
        sim.add_particles([[x, 0.06, z]], r, material=s.particle_type, v=[[0, 0, 1.0]])
        free = None
        track = []
        while sim.time < 2.0:
            sim.step(10)
            at = sim.extract_atoms()
            if at["x"].shape[0] == 0:
                break
            xa, va = at["x"][0], at["v"][0]
            pb, tb, nb = s.bucket_anchor(0)
            a, nn = geo.world_to_local(xa[0], xa[2], pb, tb, nb)
            if free is None:
                outside = not s.profile.contains(a, nn, margin=-(r + 0.005))
                if outside:
                    free = (sim.time, xa.copy(), va.copy())
            else:
                track.append((sim.time, xa[0], xa[2]))
                if sim.time - free[0] > 0.15:
                    break
        assert free is not None, "the particle never left the bucket"
        t0, x0, v0 = free
        tr = np.array(track)
        xp, zp = free_flight(x0[0], x0[2], v0[0], v0[2], tr[:, 0] - t0)
        err = np.hypot(tr[:, 1] - xp, tr[:, 2] - zp)
        assert tr[-1, 0] - t0 > 0.1
        assert err.max() < 1e-3, err.max()


@pytest.fixture(scope="module")
def small_request():
    sc = SceneConfig(buckets_measured=1)
    return MeasurementRequest(scene=sc, speed=1.2, dem=DemNumerics(frames_per_bucket=2))


def test_record_is_reproducible_and_mass_balances(small_request, tmp_path_factory):
    cache = tmp_path_factory.mktemp("fills")
    r1 = run_measurement(small_request, cache_dir=cache)
    r2 = run_measurement(small_request, cache_dir=cache)
    assert r1.inlet_mass[0] > 0.05
    assert np.array_equal(r1.outlet_mass, r2.outlet_mass)
    resid = np.asarray(r1.extra["residual_mass"])
    assert np.allclose(r1.outlet_mass + r1.fallback_mass + resid, r1.inlet_mass, rtol=1e-9)
    # the tracker's outlet equals the chute sink's exact per-tag count, plus what it already
    # saw committed to the chute (below the lip, past it) that the sink has not taken yet
    chute = r1.extra["sink_check"]["chute"]
    pending = r1.extra["sink_check"]["chute_pending"]["1"]
    assert r1.outlet_mass[0] == pytest.approx(chute.get("1", 0.0) + pending, rel=1e-9, abs=1e-12)
    assert len(r1.frames) == 2 and r1.frames[0].material == small_request.material.name


def test_fill_without_small_spheres_settles_in_the_slice():
    """A PSD with no 5 mm spheres (a random evaluation scenario, 98/2/0 %) once asked the core
    for the default skin of half the smallest radius present (7.5 mm), too thick for the 13 cm
    slice with 3 cm spheres; the settle skin is capped like the measurement's."""
    from afrlift.elevator.fill import settle_fill, settle_skin
    from afrlift.elevator.scene import time_step
    sc, mat = SceneConfig(), MaterialConfig()
    coarse = PSD(fractions=(0.98, 0.02, 0.0))
    skin = settle_skin(sc, coarse)
    assert 2.0 * (2.0 * 0.03 + skin) <= sc.width
    assert settle_skin(sc, PSD()) == 0.5 * 0.005  # the core's default wherever it fits
    fill = settle_fill(sc, mat, coarse, 0.2, seed=0, dt=time_step(mat, coarse, 0.2), max_time=0.3)
    assert len(fill.radius) > 0 and set(np.round(fill.radius, 4)) <= {0.03, 0.015}
