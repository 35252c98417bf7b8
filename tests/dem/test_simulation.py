"""The Python API against known answers: free fall, insertion by PSD, sinks, belts, VTK."""
import numpy as np
import pytest

from afrlift.dem import Arc, BeltMotion, BeltPath, Line, Material, Simulation


def test_free_fall_matches_the_parabola(wood):
    with Simulation(dt=5e-5, domain=((0, 0, -10), (1, 1, 10))) as sim:
        t = sim.add_material(wood)
        sim.add_particles([[0.5, 0.5, 1.0]], 0.01, t, v=[[0.2, 0.0, 1.0]])
        sim.step(10000)
        T = sim.time
        a = sim.extract_atoms()
    assert T == pytest.approx(0.5)
    np.testing.assert_allclose(a["x"][0], [0.5 + 0.2 * T, 0.5, 1.0 + T - 0.5 * 9.81 * T * T], rtol=1e-10)


def test_insert_box_follows_mass_fractions_without_overlap(box_sim):
    sim, t = box_sim
    n = sim.insert_box((0, 0, 0), (0.2, 0.2, 0.3), [0.03, 0.015, 0.005], [0.21, 0.17, 0.62], t,
                       mass=0.5, seed=4)
    a = sim.extract_atoms()
    assert n == sim.get_natoms() == len(a["radius"])
    masses = {r: a["mass"][np.isclose(a["radius"], r)].sum() for r in (0.03, 0.015, 0.005)}
    total = sum(masses.values())
    assert total == pytest.approx(0.5, rel=0.1)
    # counts are whole particles: each size's mass is its share of 0.5 kg within one particle
    for r, w in zip((0.03, 0.015, 0.005), (0.21, 0.17, 0.62)):
        m1 = 700 * 4 / 3 * np.pi * r**3
        assert abs(masses[r] - w * 0.5) <= 0.5 * m1 + 1e-12
    d = np.linalg.norm(a["x"][:, None] - a["x"][None], axis=2)
    np.fill_diagonal(d, np.inf)
    assert np.all(d >= (a["radius"][:, None] + a["radius"][None]) - 1e-12)


def test_insertion_is_reproducible_from_its_seed(wood):
    def positions(seed):
        with Simulation(dt=1e-5, domain=((0, 0, 0), (0.2, 0.2, 0.2))) as sim:
            t = sim.add_material(wood)
            sim.insert_box((0, 0, 0), (0.2, 0.2, 0.2), [0.01], [1.0], t, count=50, seed=seed)
            return sim.extract_atoms()["x"]
    np.testing.assert_array_equal(positions(3), positions(3))
    assert not np.array_equal(positions(3), positions(4))


def test_sink_removes_and_weighs_by_tag(wood):
    with Simulation(dt=2e-5, domain=((0, 0, -0.5), (1, 1, 1))) as sim:
        t = sim.add_material(wood)
        sim.add_sink((0, 0, -0.5), (1, 1, 0.0))
        sim.add_particles([[0.2, 0.5, 0.5], [0.5, 0.5, 0.5], [0.8, 0.5, 0.9]], [0.01, 0.01, 0.02], t,
                          tag=[1, 1, 2])
        sim.step(20000)  # 0.4 s: the first two fall 0.78 m, the third is still above 0
        masses = sim.sink_masses(0)
        left = sim.extract_atoms()
    m1 = 700 * 4 / 3 * np.pi * 0.01**3
    assert masses == {1: pytest.approx(2 * m1)}
    assert list(left["tag"]) == [2]


def test_belt_speed_ramps_with_the_acceleration(wood):
    path = BeltPath([Line((0.25, 0), (0.25, 1)), Arc((0, 1), 0.25, 0, np.pi), Line((-0.25, 1), (-0.25, 0)),
                     Arc((0, 0), 0.25, np.pi, np.pi)])
    with Simulation(dt=1e-4, domain=((-1, -1, -1), (1, 1, 2))) as sim:
        t = sim.add_material(wood)
        belt = sim.add_belt(path, speed=1.0, acceleration=2.0)
        assert sim.belt_length(belt) == pytest.approx(2 + 2 * np.pi * 0.25)
        mesh = sim.add_mesh([[0.25, -0.05, 0.2], [0.35, -0.05, 0.2], [0.35, 0.05, 0.2]], [[0, 1, 2]], t,
                            motion=BeltMotion(belt, 0.2))
        sim.add_particles([[0.9, 0.9, 1.9]], 0.01, t)
        sim.set_belt_speed(belt, 2.0)
        sim.step(2500)  # 0.25 s: reaches 2 m/s after 0.5 s at 2 m/s^2
        d, v = sim.belt_state(belt)
        assert v == pytest.approx(1.5)
        assert d == pytest.approx(1.0 * 0.25 + 0.5 * 2.0 * 0.25**2, rel=1e-3)
        # still on the up-leg: the plate went straight up by d
        np.testing.assert_allclose(sim.mesh_vertices(mesh)[0], [0.25, -0.05, 0.2 + d], atol=1e-9)


def test_write_vtk_writes_particles_and_meshes(tmp_path, box_sim):
    sim, t = box_sim
    sim.add_mesh([[0, 0, 0.1], [0.1, 0, 0.1], [0, 0.1, 0.1]], [[0, 1, 2]], t)
    sim.insert_box((0, 0, 0.2), (0.2, 0.2, 0.3), [0.01], [1.0], t, count=10, seed=0)
    parts, meshes = sim.write_vtk(tmp_path / "out" / "step0")
    # VTK XML PolyData, binary (appended raw): the XML header is text, the arrays follow it.
    text = open(parts, "rb").read().split(b"<AppendedData")[0].decode()
    assert text.startswith('<?xml version="1.0"?>\n<VTKFile type="PolyData"')
    assert 'NumberOfPoints="10"' in text and 'type="Float64" Name="radius"' in text
    mtext = open(meshes, "rb").read().split(b"<AppendedData")[0].decode()
    assert 'NumberOfPolys="1"' in mtext


def test_same_run_on_one_and_two_threads_gives_the_same_bits(wood):
    def run(threads):
        with Simulation(dt=2e-5, domain=((0, 0, 0), (0.15, 0.15, 0.3)), threads=threads) as sim:
            t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4,
                                          friction=0.5, rolling_friction=0.1))
            for k in range(3):
                n = [0.0] * 3
                n[k] = 1.0
                sim.add_plane((0, 0, 0), n, t)
            sim.insert_box((0, 0, 0.0), (0.15, 0.15, 0.3), [0.015, 0.005], [0.5, 0.5], t, mass=0.2, seed=2)
            sim.step(3000)
            return sim.extract_atoms()
    a, b = run(1), run(2)
    np.testing.assert_array_equal(a["id"], b["id"])
    np.testing.assert_array_equal(a["x"], b["x"])
    np.testing.assert_array_equal(a["omega"], b["omega"])


def test_thread_count_changed_between_steps_gives_the_same_bits():
    # dem_set_threads between steps (as tools/bench_dem.py alternates 1 and 2 threads): the
    # force pass's per-thread buffers follow the new team, and the bits do not change
    from afrlift.dem._library import lib

    def run(threads_after):
        with Simulation(dt=2e-5, domain=((0, 0, 0), (0.15, 0.15, 0.3)), threads=1) as sim:
            t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4,
                                          friction=0.5))
            sim.add_plane((0, 0, 0), (0, 0, 1), t)
            sim.insert_box((0, 0, 0.0), (0.15, 0.15, 0.3), [0.005], [1.0], t, mass=0.1, seed=3)
            sim.step(500)
            for threads in threads_after:
                sim._call(lib.dem_set_threads, threads)
                sim.step(200)
            return sim.extract_atoms()
    a, b = run([1, 1, 1]), run([2, 1, 4])
    np.testing.assert_array_equal(a["x"], b["x"])
    np.testing.assert_array_equal(a["omega"], b["omega"])


def test_extract_variable_knows_kinetic_energy(wood):
    with Simulation(dt=1e-5, gravity=(0, 0, 0), domain=((0, 0, 0), (1, 1, 1))) as sim:
        t = sim.add_material(wood)
        sim.add_particles([[0.5, 0.5, 0.5]], 0.01, t, v=[[1.0, 0, 0]], omega=[[0, 0, 10.0]])
        m = 700 * 4 / 3 * np.pi * 0.01**3
        assert sim.extract_variable("ke") == pytest.approx(0.5 * m + 0.5 * 0.4 * m * 1e-4 * 100)
        with pytest.raises(ValueError, match="unknown variable 'nope'"):
            sim.extract_variable("nope")


def _cohesive_equilibrium_overlap(young, poisson, cohesion, r):
    """Overlap of two equal spheres at which Hertz balances SJKR (bisection)."""
    y_eff, r_eff = young / (2 * (1 - poisson ** 2)), r / 2

    def net(o):
        d = 2 * r - o
        area = -np.pi / 4 * (d - 2 * r) * d * d * (d + 2 * r) / (d * d)
        return 4 / 3 * y_eff * np.sqrt(r_eff * o) * o - cohesion * area

    lo, hi = 1e-15, 0.5 * r
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if net(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("reduce, expected", [(False, 1.28871503464885), (True, 2.0)])
def test_cohesive_pair_spin_down_follows_liggghts_tangential_reduce(reduce, expected):
    # dem_core/tests/test_cohesion.cpp's case: LIGGGHTS-PUBLIC 3.8.0 gives 1.28871503464885
    # rad/s with its default (reduce off); with reduce on no friction is left at equilibrium.
    r = 0.005
    mat = Material(young=5e6, poisson=0.3, density=700.0, restitution=0.5, friction=0.5,
                   cohesion=1e5)
    o = _cohesive_equilibrium_overlap(5e6, 0.3, 1e5, r)
    with Simulation(dt=1e-6, gravity=(0, 0, 0), domain=((-0.05,) * 3, (0.05,) * 3), skin=0.5 * r,
                    tangential_reduce=reduce) as sim:
        t = sim.add_material(mat)
        sim.add_particles([[-(r - o / 2), 0, 0], [r - o / 2, 0, 0]], radius=r, material=t,
                          omega=[[0, 2.0, 0], [0, 0, 0]])
        sim.step(20000)
        at = sim.extract_atoms()
        assert at["omega"][np.argsort(at["id"])[0], 1] == pytest.approx(expected, rel=1e-6)
