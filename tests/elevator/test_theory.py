"""Pole theory and free flight: the numbers docs/design.md quotes, and the first-release trend."""
import math

import numpy as np
import pytest

from afrlift.elevator import SceneConfig
from afrlift.elevator.geometry import BucketProfile
from afrlift.elevator.theory import (discharge_regime, drag_flight, first_release_angle,
                                     free_flight, pole_distance)


@pytest.mark.parametrize("speed,h", [(0.5, 2.45), (1.0, 0.61), (1.5, 0.27), (2.0, 0.15)])
def test_pole_distance_matches_design_numbers(speed, h):
    assert pole_distance(speed, 0.25) == pytest.approx(h, abs=0.005)


def test_regime_spans_gravity_mixed_centrifugal_over_the_article_range():
    regimes = [discharge_regime(v, 0.25, 0.14) for v in (0.5, 1.0, 1.5, 2.0)]
    assert regimes == ["gravity", "gravity", "mixed", "centrifugal"]


def test_pole_distance_rejects_non_positive_speed():
    with pytest.raises(ValueError, match="speed"):
        pole_distance(0.0, 0.25)


def test_free_flight_is_the_parabola():
    t = np.linspace(0, 0.5, 11)
    x, z = free_flight(0.1, 0.4, 2.0, 1.0, t)
    assert np.allclose(x, 0.1 + 2.0 * t)
    assert np.allclose(z, 0.4 + t - 0.5 * 9.81 * t ** 2)


def test_drag_flight_reaches_the_drag_law_terminal_speed():
    r, rho = 0.005, 80.0
    out = drag_flight(0, 0, 0, 0, 6.0, r, rho)
    vt = -out[-1, 4]
    # terminal: m g = 1/2 rho_a Cd pi r^2 vt^2 with Schiller–Naumann Cd at Re(vt)
    re = 1.2 * vt * 2 * r / 1.8e-5
    cd = 24 / re * (1 + 0.15 * re ** 0.687) if re <= 1000 else 0.44
    m = rho * 4 / 3 * math.pi * r ** 3
    assert 0.5 * 1.2 * cd * math.pi * r * r * vt * vt == pytest.approx(m * 9.81, rel=1e-3)


def test_drag_free_flight_equals_parabola_without_air():
    out = drag_flight(0, 0, 1.5, 0.5, 0.4, 0.005, 600, air_density=1e-12, viscosity=1e-12)
    x, z = free_flight(0, 0, 1.5, 0.5, out[:, 0])
    assert np.max(np.hypot(out[:, 1] - x, out[:, 2] - z)) < 1e-6


def test_first_release_comes_earlier_in_the_centrifugal_than_in_the_gravity_regime():
    # fluid pole theory: in the gravity regime a 40 % fill first spills shortly before the top;
    # once the pole is inside the pulley the lip (the outermost point) spills at the arc entry
    prof = BucketProfile.from_scene(SceneConfig())
    slow, fast = (first_release_angle(prof, v, 0.25, fill=0.4) for v in (0.5, 2.0))
    assert -math.pi / 2 < slow < 0.0
    assert fast == pytest.approx(-math.pi / 2)
