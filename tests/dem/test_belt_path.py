"""The DEM core is the one implementation of a belt path: its points, tangents, normals and
length (BeltPath.frames/length), where it has carried a mesh riding it, and the time-step
limits; each checked against hand-computed values and named errors."""
import math

import numpy as np
import pytest

from afrlift.dem import (Arc, BeltMotion, BeltPath, DemArgumentError, Line, Material, Simulation,
                         timestep_limits)

R = 0.25
# a stadium in the x-z plane: up at x = +R, over the top arc to x = -R, down, round the bottom
STADIUM = BeltPath([Line((R, 0), (R, 1)), Arc((0, 1), R, 0, math.pi), Line((-R, 1), (-R, 0)),
                    Arc((0, 0), R, math.pi, math.pi)])
LENGTH = 2.0 + 2 * math.pi * R


def test_length_is_the_sum_of_the_segments():
    assert STADIUM.length == pytest.approx(LENGTH, rel=1e-15)


def test_frame_on_a_line_is_the_interpolated_point_and_its_direction():
    p, t, n = STADIUM.frames([0.3, 1.5 + 2.0 * math.pi * R / 2])
    assert np.allclose(p[0], [R, 0.0, 0.3], atol=1e-15)
    assert np.allclose(t[0], [0.0, 0.0, 1.0], atol=1e-15)
    # in-plane normal = (u x w) x tangent = (-y) x z = -x
    assert np.allclose(n[0], [-1.0, 0.0, 0.0], atol=1e-15)
    # second line, 0.5 m below its start at (-R, 1), going down
    assert np.allclose(p[1], [-R, 0.0, 0.5], atol=1e-15)
    assert np.allclose(t[1], [0.0, 0.0, -1.0], atol=1e-15)
    assert np.allclose(n[1], [1.0, 0.0, 0.0], atol=1e-15)


def test_frame_on_an_arc_is_the_point_at_the_swept_angle():
    theta = 0.7
    p, t, n = STADIUM.frames(1.0 + R * theta)
    assert np.allclose(p[0], [R * math.cos(theta), 0.0, 1.0 + R * math.sin(theta)], atol=1e-15)
    assert np.allclose(t[0], [-math.sin(theta), 0.0, math.cos(theta)], atol=1e-15)
    assert np.allclose(n[0], [-math.cos(theta), 0.0, -math.sin(theta)], atol=1e-15)


def test_arc_length_is_taken_modulo_the_length():
    s = np.array([0.3, 1.0 + 0.2])
    base = STADIUM.frames(s)
    for shift in (LENGTH, -LENGTH, 7 * LENGTH):
        for a, b in zip(base, STADIUM.frames(s + shift)):
            assert np.allclose(a, b, atol=1e-12)


def test_frame_in_a_tilted_plane_maps_plane_coordinates_to_the_axes():
    origin, u, w = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 1.0])
    path = BeltPath(STADIUM.segments, origin=origin, u_axis=u, w_axis=w)
    w_hat = w / np.linalg.norm(w)
    p, t, n = path.frames(0.3)
    assert np.allclose(p[0], origin + R * u + 0.3 * w_hat, atol=1e-15)
    assert np.allclose(t[0], w_hat, atol=1e-15)
    assert np.allclose(n[0], np.cross(np.cross(u, w_hat), w_hat), atol=1e-15)


def test_bad_arc_lengths_and_segments_are_named_errors():
    with pytest.raises(DemArgumentError, match=r"s\[1\] = nan is invalid: an arc length must be finite"):
        STADIUM.frames([0.0, math.nan])
    with pytest.raises(DemArgumentError, match=r"s\[0\] = inf is invalid"):
        STADIUM.frames(math.inf)
    with pytest.raises(ValueError, match=r"s must be a scalar or 1-D"):
        STADIUM.frames(np.zeros((2, 2)))
    with pytest.raises(DemArgumentError, match=r"belt path is not closed"):
        BeltPath([Line((0, 0), (1, 0))]).frames(0.0)
    with pytest.raises(DemArgumentError, match=r"segment 1 holds a non-finite number \(nan at column 5\)"):
        BeltPath([Line((R, 0), (R, 1)), Arc((0, 1), R, 0, math.nan)]).length
    with pytest.raises(DemArgumentError, match=r"segment 0 is an arc with radius <= 0"):
        BeltPath([Arc((0, 0), 0.0, 0.0, 2 * math.pi)]).length
    with pytest.raises(DemArgumentError, match=r"segment 1 does not start where segment 0 ends"):
        BeltPath([Line((R, 0), (R, 1)), Line((0, 5), (R, 0))]).length
    with pytest.raises(DemArgumentError, match=r"axes u and w must be non-zero and not parallel"):
        BeltPath(STADIUM.segments, u_axis=(1, 0, 0), w_axis=(2, 0, 0)).length
    with pytest.raises(ValueError, match=r"BeltPath.segments\[0\] is str"):
        BeltPath(["line"]).length
    with pytest.raises(ValueError, match=r"BeltPath.origin must be 3 finite numbers"):
        BeltPath(STADIUM.segments, origin=(0, math.nan, 0)).length


def test_mesh_riding_a_belt_is_where_the_core_frame_says():
    speed, s0, steps, dt = 0.8, 0.9, 2500, 1e-4
    with Simulation(dt=dt, gravity=(0, 0, 0), domain=((-1, -1, -1), (1, 1, 2))) as sim:
        t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0))
        belt = sim.add_belt(STADIUM, speed=speed)
        p0, t0, n0 = (a[0] for a in STADIUM.frames(s0))
        # a triangle with a vertex on the attachment point, one along the tangent, one outward
        tri = np.array([p0, p0 + 0.05 * t0, p0 + 0.05 * n0 + np.array([0, 0.05, 0])])
        mesh = sim.add_mesh(tri, [[0, 1, 2]], t, motion=BeltMotion(belt, s0))
        sim.step(steps)
        s, p, tan, nor = sim.belt_frame_of_mesh(mesh)
        assert s == pytest.approx(s0 + speed * steps * dt, rel=1e-12)
        want = [a[0] for a in STADIUM.frames(s)]
        assert np.allclose(p, want[0], atol=1e-14) and np.allclose(tan, want[1], atol=1e-14)
        assert np.allclose(nor, want[2], atol=1e-14)
        # s = 1.1 is 0.1 m along the top arc: the mesh's first vertex is there
        theta = (s - 1.0) / R
        assert np.allclose(sim.mesh_vertices(mesh)[0],
                           [R * math.cos(theta), 0.0, 1.0 + R * math.sin(theta)], atol=1e-12)
        static = sim.add_mesh(tri, [[0, 1, 2]], t)
        with pytest.raises(DemArgumentError, match=rf"mesh = {static} does not ride a belt"):
            sim.belt_frame_of_mesh(static)
        with pytest.raises(DemArgumentError, match=r"mesh = 9 is not a mesh"):
            sim.belt_frame_of_mesh(9)


def test_timestep_limits_of_a_material_are_the_rayleigh_and_hertz_times():
    m = Material(young=5e6, poisson=0.3, density=700.0)
    r = 0.005
    got = timestep_limits(m, r, hertz_velocity=2.0)
    g = m.young / (2 * (1 + m.poisson))
    assert got["rayleigh"] == pytest.approx(math.pi * r * math.sqrt(m.density / g)
                                            / (0.1631 * m.poisson + 0.8766), rel=1e-14)
    mass = m.density * 4 / 3 * math.pi * r ** 3
    y_eff = m.young / (2 * (1 - m.poisson ** 2))
    assert got["hertz"] == pytest.approx(
        2.87 * ((mass / 2) ** 2 / (r / 2 * y_eff ** 2 * 2.0)) ** 0.2, rel=1e-14)
    with Simulation(dt=1e-6) as sim:  # the same numbers the step check uses
        sim.add_particles([[0.5, 0.5, 0.5]], r, sim.add_material(m))
        assert sim.timestep_limits() == got
    with pytest.raises(DemArgumentError, match=r"radius = -1 is invalid"):
        timestep_limits(m, -1.0)
    with pytest.raises(DemArgumentError, match=r"hertz_velocity = 0 is invalid"):
        timestep_limits(m, r, hertz_velocity=0.0)
