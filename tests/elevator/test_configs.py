"""Config validation (key, value, range in the message) and unit conversions."""
import math

import pytest

from afrlift.elevator import PSD, Infeed, MaterialConfig, SceneConfig
from afrlift.elevator.geometry import BucketProfile, window_geometry


def test_psd_defaults_are_mass_fractions_over_the_article_radii():
    p = PSD()
    assert p.radii == (0.03, 0.015, 0.005) and p.basis == "mass"


@pytest.mark.parametrize("fr", [(0.5, 0.5, 0.5), (0.2, 0.2, 0.2), (1.2, -0.1, -0.1)])
def test_psd_rejects_bad_sums_and_negative_entries(fr):
    with pytest.raises(ValueError, match="PSD.fractions"):
        PSD(fractions=fr)


def test_psd_count_and_mass_fractions_convert_both_ways():
    m = PSD(fractions=(0.21, 0.17, 0.62))
    c = PSD(fractions=tuple(m.count_fractions()), basis="count")
    assert c.mass_fractions() == pytest.approx(m.mass_fractions())
    # equal mass per class: count ratio is the inverse volume ratio
    u = PSD().count_fractions()
    assert u[2] / u[0] == pytest.approx(6.0 ** 3)


def test_infeed_feed_velocity_to_mass_flow_and_units():
    area, rho = 0.05 * 0.3, 360.0
    f = Infeed(0.5, "m/s")
    assert f.mass_flow(area, rho) == pytest.approx(360 * 0.5 * 0.015)
    assert f.tonnes_per_hour(area, rho) == pytest.approx(f.mass_flow(area, rho) * 3.6)
    assert Infeed(3.6, "t/h").mass_flow(area, rho) == pytest.approx(1.0)
    assert Infeed(2.0, "kg/s").mass_flow(area, rho) == 2.0


def test_infeed_rejects_unknown_unit_and_non_positive_value():
    with pytest.raises(ValueError, match="Infeed.unit"):
        Infeed(1.0, "l/min")
    with pytest.raises(ValueError, match=r"Infeed.value' = 0"):
        Infeed(0.0)


def test_material_rejects_out_of_range_values_naming_them():
    with pytest.raises(ValueError, match=r"MaterialConfig.restitution' = 1.5 .*\[0.01, 1.0\]"):
        MaterialConfig(restitution=1.5)
    with pytest.raises(ValueError, match="rolling_model"):
        MaterialConfig(rolling_model="sds")
    with pytest.raises(ValueError, match="bulk_density"):
        MaterialConfig(density=100.0, bulk_density=200.0)


def test_scene_rejects_bad_geometry():
    with pytest.raises(ValueError, match="SceneConfig.mode"):
        SceneConfig(mode="boot")
    with pytest.raises(ValueError, match="front_lip_angle"):
        SceneConfig(front_lip_angle=89.0)
    with pytest.raises(ValueError, match="slice_width"):
        SceneConfig(slice_width=0.05)
    with pytest.raises(ValueError, match="unknown key"):
        SceneConfig.from_dict({"pully_radius": 0.3})


def test_window_must_lie_on_the_heads_front_wall():
    sc = SceneConfig()
    x_front = sc.lip_radius + sc.lip_clearance + sc.chute_width      # hand: 0.39 + 0.02 + 0.15
    assert x_front == pytest.approx(0.56) and sc.window[1] <= x_front
    with pytest.raises(ValueError, match=r"window.*hood's front wall \(0\.560 m"):
        SceneConfig(window=(0.05, 0.80, -0.55, 0.40))                # past the hood's front wall
    with pytest.raises(ValueError, match=r"window.*roof \(0\.470 m\)"):
        SceneConfig(window=(0.05, 0.56, -0.55, 0.60))                # above the roof
    SceneConfig(window=(0.05, 0.80, -0.55, 0.40), chute_width=0.39)  # a wider chute takes it


def test_bucket_capacity_is_the_section_area_times_width():
    sc = SceneConfig()
    prof = BucketProfile.from_scene(sc)
    b, c, l, t = prof.corners
    # trapezoid-like quadrilateral by the shoelace formula, checked against a grid count
    a, n, w = prof.sample(5e-4)
    assert prof.area == pytest.approx(a.size * w, rel=0.01)
    assert prof.capacity_litres(0.3) == pytest.approx(1000 * prof.area * 0.3)
    assert l[1] == pytest.approx(sc.bucket_projection)


def test_window_regions_derive_from_the_chute_lip():
    sc = SceneConfig()
    w = window_geometry(sc)
    x0, x1, z0, z1 = w.fallback_region
    assert x1 == pytest.approx(w.lip_x) and z1 == pytest.approx(w.lip_z)
    rx0, rx1, rz0, rz1 = w.reward_window
    assert w.x_min <= rx0 < w.lip_x < rx1 <= w.x_max
    assert w.z_min <= rz0 < w.lip_z < rz1 <= w.z_max


def test_configs_round_trip_through_dicts():
    for obj in (SceneConfig(), MaterialConfig(), PSD((0.43, 0.05, 0.52)), Infeed(2.0, "t/h")):
        assert type(obj).from_dict(obj.to_dict()) == obj
