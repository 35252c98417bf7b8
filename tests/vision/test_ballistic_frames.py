"""The stand-in frame source: analytic free flight, window filtering, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from ballistic_frames import (G, RADII, BallisticHead, _fly, ballistic_frames,
                                             random_ballistic_frames)


def test_flight_with_negligible_drag_is_the_parabola():
    p = {"x0": np.array([0.3]), "z0": np.array([0.2]), "vx0": np.array([1.5]), "vz0": np.array([0.4])}
    t = np.array([0.25])
    x, z, vx, vz = _fly(p, t, tau=1e6)
    assert x[0] == pytest.approx(0.3 + 1.5 * 0.25, abs=1e-6)
    assert z[0] == pytest.approx(0.2 + 0.4 * 0.25 - 0.5 * G * 0.25 ** 2, abs=1e-5)
    assert vz[0] == pytest.approx(0.4 - G * 0.25, abs=1e-5)


def test_drag_slows_light_particles_toward_terminal_velocity():
    p = {"x0": np.zeros(1), "z0": np.zeros(1), "vx0": np.array([2.0]), "vz0": np.zeros(1)}
    _, _, vx, vz = _fly(p, np.array([5.0]), tau=0.35)
    assert abs(vx[0]) < 1e-5 and vz[0] == pytest.approx(-G * 0.35, rel=1e-4)


def test_frames_hold_only_window_particles_of_the_three_radii():
    head = BallisticHead()
    frames = ballistic_frames(1.5, "wood", (0.3, 0.3, 0.4), n_frames=4, seed=2, head=head)
    g = head.window
    assert sum(len(f) for f, _ in frames) > 100
    for f, geom in frames:
        assert geom == g
        assert set(np.unique(f.radius)) <= set(RADII)
        assert (f.u + f.radius > 0).all() and (f.u - f.radius < g.width).all()
        assert (f.w + f.radius > 0).all() and (f.w - f.radius < g.height).all()
        assert (f.depth > 0).all()


def test_frames_are_deterministic_in_the_seed():
    a = random_ballistic_frames(5, seed=3)
    b = random_ballistic_frames(5, seed=3)
    c = random_ballistic_frames(5, seed=4)
    assert all(np.array_equal(x.u, y.u) for (x, _), (y, _) in zip(a, b))
    assert not all(len(x) == len(y) and np.array_equal(x.u, y.u) for (x, _), (y, _) in zip(a, c))
    assert {f.material for f, _ in random_ballistic_frames(12, seed=0, frames_per_run=6)} == {"wood", "paper"}


def test_faster_belt_throws_wood_further_toward_the_chute():
    def mean_u(speed):
        fr = ballistic_frames(speed, "wood", (0.0, 0.0, 1.0), n_frames=6, seed=1)
        return np.mean(np.concatenate([f.u for f, _ in fr]))
    assert mean_u(2.0) > mean_u(0.7)


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match=r"psd must be 3 non-negative mass fractions"):
        ballistic_frames(1.0, "wood", (0.5, 0.6, 0.1), n_frames=1, seed=0)
    with pytest.raises(ValueError, match=r"speed must be a number in \[0.3, 3.0\], got 9"):
        ballistic_frames(9, "wood", (1, 0, 0), n_frames=1, seed=0)
    with pytest.raises(ValueError, match=r"material must be one of .*'coal'"):
        ballistic_frames(1.0, "coal", (1, 0, 0), n_frames=1, seed=0)
