"""Bad input raises an exception naming what is wrong; it never takes the interpreter down."""
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from afrlift.dem import DemError, Material, Simulation, Translation


def make():
    sim = Simulation(dt=1e-5, domain=((0, 0, 0), (1, 1, 1)))
    t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0))
    return sim, t


def test_negative_radius_is_refused_with_its_name():
    sim, t = make()
    with pytest.raises(ValueError, match=r"radius\[1\] = -0.01"):
        sim.add_particles([[0.5, 0.5, 0.5], [0.2, 0.2, 0.2]], [0.01, -0.01], t)
    assert sim.get_natoms() == 0


def test_nan_position_and_wrong_shape_are_refused():
    sim, t = make()
    with pytest.raises(ValueError, match=r"x\[0\] is not finite"):
        sim.add_particles([[math.nan, 0.5, 0.5]], 0.01, t)
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        sim.add_particles(np.zeros((2, 2)), 0.01, t)
    with pytest.raises(ValueError, match="outside the domain"):
        sim.add_particles([[2.0, 0.5, 0.5]], 0.01, t)


def test_unknown_material_is_refused():
    sim, _ = make()
    with pytest.raises(ValueError, match="not a material type"):
        sim.add_particles([[0.5, 0.5, 0.5]], 0.01, 7)
    with pytest.raises(ValueError, match="not a material type"):
        sim.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], 3)


def test_material_values_are_checked_by_name():
    with pytest.raises(ValueError, match=r"Material.poisson = 0.7"):
        Material(young=1e6, poisson=0.7, density=1000)
    with pytest.raises(ValueError, match=r"Material.rolling_model = 'abc'"):
        Material(young=1e6, poisson=0.3, density=1000, rolling_model="abc")


def test_tangential_reduce_must_be_a_boolean():
    with pytest.raises(ValueError, match=r"tangential_reduce must be True or False, got 1"):
        Simulation(dt=1e-5, tangential_reduce=1)
    sim, _ = make()
    from afrlift.dem._library import lib
    with pytest.raises(ValueError, match=r"tangential_reduce = 2 is invalid: allowed 0 \(off"):
        sim._call(lib.dem_set_tangential_reduce, 2)


def test_mesh_with_bad_vertex_index_is_refused():
    sim, t = make()
    with pytest.raises(ValueError, match=r"triangles\[0\] refers to vertex 5"):
        sim.add_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 5]], t)


def test_use_after_close_raises():
    sim, t = make()
    sim.close()
    with pytest.raises(RuntimeError, match="closed"):
        sim.step(1)
    with pytest.raises(RuntimeError, match="closed"):
        sim.extract_atoms()
    sim.close()  # closing twice is harmless


def test_too_large_time_step_is_refused_with_the_limit():
    sim = Simulation(dt=1e-3, domain=((0, 0, 0), (1, 1, 1)))
    t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0))
    sim.add_particles([[0.5, 0.5, 0.5]], 0.005, t)
    with pytest.raises(ValueError, match=r"dt = 0.001 s is too large: it must be at most"):
        sim.step(1)


def test_particle_leaving_the_domain_stops_the_run():
    sim, t = make()
    sim.add_particles([[0.5, 0.5, 0.02]], 0.01, t, v=[[0, 0, -5.0]])
    with pytest.raises(DemError, match="left the domain"):
        sim.step(2000)


def test_belt_path_must_be_closed():
    from afrlift.dem import BeltPath, Line
    sim, t = make()
    with pytest.raises(ValueError, match="not closed"):
        sim.add_belt(BeltPath([Line((0, 0), (1, 0))]), speed=1.0)


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=150, deadline=None)
@given(x=st.lists(st.lists(finite, min_size=0, max_size=4), min_size=0, max_size=4),
       r=st.one_of(finite, st.lists(finite, max_size=5)),
       material=st.one_of(st.integers(-3, 3), st.floats(allow_nan=True)),
       v=st.one_of(st.none(), st.lists(st.lists(finite, min_size=3, max_size=3), max_size=3)))
def test_fuzzed_add_particles_raises_or_adds(x, r, material, v):
    sim, t = make()
    try:
        ids = sim.add_particles(x, r, material, v=v)
    except (ValueError, RuntimeError):
        assert sim.get_natoms() == 0
    else:
        assert sim.get_natoms() == len(ids)
        sim.step(1)
    sim.close()


@settings(max_examples=100, deadline=None)
@given(verts=st.lists(st.lists(finite, min_size=3, max_size=3), min_size=0, max_size=5),
       tris=st.lists(st.lists(st.integers(-2, 6), min_size=3, max_size=3), min_size=0, max_size=4),
       vel=st.lists(finite, min_size=0, max_size=4))
def test_fuzzed_meshes_and_motions_raise_or_work(verts, tris, vel):
    sim, t = make()
    try:
        mesh = sim.add_mesh(verts, np.asarray(tris, dtype=np.int64).reshape(-1, 3), t)
        sim.set_motion(mesh, Translation(vel))
        sim.add_particles([[0.5, 0.5, 0.5]], 0.01, t)
        sim.step(3)
    except (ValueError, RuntimeError) as e:
        # the message names the argument at fault
        assert re.search(r"\b(n_)?(vertices|triangles)\b|Translation\.velocity", str(e)), str(e)
    sim.close()


@settings(max_examples=60, deadline=None)
@given(dt=finite, lo=st.lists(finite, min_size=3, max_size=3), hi=st.lists(finite, min_size=3, max_size=3),
       threads=st.integers(-2, 4))
def test_fuzzed_construction_raises_or_builds(dt, lo, hi, threads):
    try:
        sim = Simulation(dt=dt, domain=(lo, hi), threads=threads)
    except (ValueError, RuntimeError) as e:
        # the message names the argument at fault
        assert re.search(r"^(dt|domain|threads)\b", str(e)), str(e)
        return
    sim.close()
