"""Hostile arguments to the DEM API: each one ends in a named error or a sound result, never in
a signal, a hang or NaN (the fast probes; tools/fuzz_dem.py runs the long seeded fuzz)."""
import math
import warnings

import numpy as np
import pytest

from afrlift.dem import (DemArgumentError, DemInsertionError, DemInsertionShortfall, Material,
                         Simulation)

WOOD = Material(young=5e6, poisson=0.3, density=700.0)


# ---- cell grid ----------------------------------------------------------------------------
def test_domain_of_2_to_the_64_cells_is_gridded_within_the_cap():
    # 2^22 x 2^21 x 2^21 cells of 1 m: 2^64 cells, which wrapped to 0 in 64-bit integers
    with Simulation(dt=1e-5, domain=((0, 0, 0), (2 ** 22 + .5, 2 ** 21 + .5, 2 ** 21 + .5)),
                    skin=0.2) as sim:
        t = sim.add_material(WOOD)
        sim.add_particles([[10.0, 10.0, 10.0]], 0.4, t)
        sim.step(1)
        x = sim.extract_atoms()["x"][0]
        # free fall for one step of velocity Verlet: z drops by g dt^2 / 2
        assert x[2] == pytest.approx(10.0 - 0.5 * 9.81 * 1e-10, abs=1e-12)


def test_domain_whose_length_overflows_is_refused_by_name():
    with pytest.raises(DemArgumentError, match=r"domain cannot be gridded: hi - lo along axis 0"):
        Simulation(dt=1e-5, domain=((-1e308, 0, 0), (1e308, 1, 1)))


def test_radius_spread_of_1e12_steps_without_overflow():
    # the large sphere's search reach, (2 r + skin) / cell, is 1e11 cells: more than an int
    with Simulation(dt=1e-6, domain=((0, 0, 0), (1e6, 1e6, 1e6)), skin=1e-6) as sim:
        t = sim.add_material(Material(young=1e-3, poisson=0.3, density=1000.0))
        sim.add_particles([[5e5, 5e5, 5e5], [10.0, 10.0, 10.0]], [1e5, 1e-7], t)
        sim.step(2)
        x = sim.extract_atoms()["x"]
        assert np.all(np.isfinite(x)) and sim.extract_variable("pairs") == 0


# ---- insertion ----------------------------------------------------------------------------
def _box_sim():
    sim = Simulation(dt=1e-5, domain=((0, 0, 0), (1, 1, 1)))
    return sim, sim.add_material(WOOD)


def test_insertion_of_ten_million_into_a_small_box_stops_and_warns_with_the_numbers():
    sim, t = _box_sim()
    with pytest.warns(DemInsertionShortfall, match=r"placed (\d+) of the 10000000 particles") as w:
        n = sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, count=10 ** 7)
    r = sim.last_insertion
    assert r.requested == 10 ** 7 and r.inserted == n == sim.get_natoms() and r.stopped
    # 0.384 of the box over one sphere's volume: the random-sequential-packing estimate
    assert r.capacity == pytest.approx(0.384 * 1e-3 / (4 / 3 * math.pi * 1e-6))
    assert 0 < n < r.capacity
    assert "holds about 92 particles" in str(w[0].message)
    # what was placed does not overlap
    a = sim.extract_atoms()
    d = np.linalg.norm(a["x"][:, None] - a["x"][None], axis=2) + np.eye(n)
    assert d.min() >= 0.02 - 1e-12
    assert r.inserted_mass == pytest.approx(a["mass"].sum(), rel=1e-12)
    sim.close()


def test_insertion_shortfall_can_raise_or_be_ignored():
    sim, t = _box_sim()
    with pytest.raises(DemInsertionError, match=r"insert_box placed \d+ of the 500"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, count=500, shortfall="raise")
    placed = sim.get_natoms()
    assert placed == sim.last_insertion.inserted > 0  # what was placed stays
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        n = sim.insert_box((0, 0, 0.5), (0.1, 0.1, 0.6), [0.01], [1.0], t, count=500,
                           shortfall="ignore")
    assert sim.get_natoms() == placed + n
    with pytest.raises(ValueError, match=r"shortfall = 'loud' is invalid"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, count=1, shortfall="loud")
    sim.close()


def test_insertion_that_fits_reports_no_shortfall():
    sim, t = _box_sim()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        n = sim.insert_box((0, 0, 0), (0.5, 0.5, 0.5), [0.01], [1.0], t, count=200, seed=4)
    assert n == 200 and sim.last_insertion.requested == 200 and not sim.last_insertion.stopped
    sim.close()


@pytest.mark.parametrize("mass", [math.inf, -1.0, 0.0, math.nan])
def test_insertion_mass_must_be_finite_and_positive(mass):
    sim, t = _box_sim()
    with pytest.raises(ValueError, match=r"mass = .* kg is invalid: must be a finite mass > 0"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, mass=mass)
    sim.close()


def test_insertion_of_a_huge_finite_mass_stops_at_the_full_box():
    sim, t = _box_sim()
    with pytest.warns(DemInsertionShortfall, match=r"placed \d+ of the \d+ particles"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01, 0.005], [0.5, 0.5], t, mass=1e6)
    assert sim.last_insertion.requested > 10 ** 9 and sim.last_insertion.stopped
    with pytest.raises(DemArgumentError, match=r"total_mass = 1e\+30 kg asks for .* at most 2\^53"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, mass=1e30)
    sim.close()


@pytest.mark.parametrize("count", [0, -5, 2 ** 63, True, 3.0])
def test_insertion_count_must_be_a_positive_integer(count):
    sim, t = _box_sim()
    with pytest.raises(ValueError, match=r"count = .* is invalid"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, count=count)
    sim.close()


def test_insertion_seed_must_be_an_unsigned_64_bit_integer():
    sim, t = _box_sim()
    with pytest.raises(ValueError, match=r"seed = -1 is invalid"):
        sim.insert_box((0, 0, 0), (0.1, 0.1, 0.1), [0.01], [1.0], t, count=1, seed=-1)
    sim.close()


# ---- smaller inputs -------------------------------------------------------------------------
def test_int64_triangle_index_is_not_wrapped_to_int32():
    sim, t = _box_sim()
    tri = np.array([[0, 1, 2 ** 32 + 2]], dtype=np.int64)  # 2**32 + 2 wrapped to 2 before
    with pytest.raises(ValueError, match=r"triangles\[0\] refers to vertex 4294967298; allowed 0..2"):
        sim.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], tri, t)
    tri[0, 2] -= 2 ** 32
    assert sim.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], tri, t) == 0
    sim.close()


@pytest.mark.parametrize("name", ["young", "poisson", "density", "restitution", "friction",
                                  "rolling_friction", "cohesion"])
@pytest.mark.parametrize("value", [True, False, np.bool_(True), "0.3", None])
def test_material_refuses_booleans_and_non_numbers_by_name(name, value):
    kwargs = dict(young=5e6, poisson=0.3, density=700.0)
    kwargs[name] = value
    with pytest.raises(ValueError, match=rf"Material\.{name} = .* is invalid: must be a real number"):
        Material(**kwargs)


def test_material_accepts_numpy_scalars_as_floats():
    m = Material(young=np.float32(5e6), poisson=np.float64(0.3), density=np.int64(700),
                 restitution=np.float32(0.5), friction=np.int32(0))
    assert m == Material(young=5e6, poisson=0.3, density=700.0, restitution=0.5, friction=0.0)
    assert all(type(getattr(m, k)) is float for k in ("young", "poisson", "density", "friction"))
    with Simulation(dt=1e-5) as sim:
        assert sim.add_material(m) == 0


@pytest.mark.parametrize("call, pattern", [
    (lambda s, t: s.step(True), r"n must be a non-negative integer"),
    (lambda s, t: s.step(2 ** 63), r"n must be a non-negative integer"),
    (lambda s, t: s.set_belt_speed(True, 1.0), r"belt = True is invalid"),
    (lambda s, t: s.add_plane((0, 0, 0), (0, 0, 1), 2 ** 40), r"material = 1099511627776 is invalid"),
    (lambda s, t: s.set_pair(t, t, restitution="0.5"), r"restitution = '0.5' is invalid"),
    (lambda s, t: s.sink_masses(-1), r"sink = -1 is not a sink"),
])
def test_ids_and_numbers_of_the_wrong_kind_are_refused_by_name(call, pattern):
    sim, t = _box_sim()
    with pytest.raises(ValueError, match=pattern):
        call(sim, t)
    sim.close()


def test_periodic_that_is_not_three_flags_is_refused_by_name():
    with pytest.raises(ValueError, match=r"periodic must have 3 entries"):
        Simulation(dt=1e-5, periodic=5)


@pytest.mark.parametrize("lo", [[True, False, True], np.zeros(3, dtype=bool)])
def test_boolean_coordinates_are_refused_by_name(lo):
    # (True, False, True) became the box corner (1, 0, 1): a box of a million spheres
    sim, t = _box_sim()
    with pytest.raises(ValueError, match=r"lo must be numbers, got booleans"):
        sim.insert_box(lo, (0.1, 0.1, 0.1), [0.01], [1.0], t, count=1)
    with pytest.raises(ValueError, match=r"x must be numbers, got booleans"):
        sim.add_particles([[0.5, True, 0.5]], 0.01, t)
    sim.close()


@pytest.mark.parametrize("omega", [None, "1", True, math.nan])
def test_rotation_rate_must_be_a_finite_number(omega):
    from afrlift.dem import Rotation
    with pytest.raises(ValueError, match=r"Rotation.omega must be a finite number"):
        Rotation((0, 0, 0), (0, 0, 1), omega)
