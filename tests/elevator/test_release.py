"""Where material first leaves a bucket at the head, theory against DEM.

Theory (``theory.lip_release_angle``): material at the lip, on the inside of the front plate,
leaves over the lip once the resultant of gravity and the centrifugal force pushes it along the
plate past the lip against Coulomb friction; the faster the belt, the earlier (smaller bucket
angle from the top). It applies where material *is* at the lip: a brim-full bucket. With the
mass-balance fill of the head mode (m_dot * pitch / v, so 36 % of capacity at 1.5 m/s) the
content sits at the bottom of the bucket and must first slide the length of the front plate
while the bucket turns, which is why partially filled buckets release *later* at higher speed.
"""
import math

import numpy as np
import pytest

from afrlift.elevator import DemNumerics, Infeed, MeasurementRequest, SceneConfig
from afrlift.elevator.geometry import BucketProfile
from afrlift.elevator.theory import lip_release_angle

PROFILE = BucketProfile.from_scene(SceneConfig())


def test_lip_release_angle_decreases_with_speed_in_the_centrifugal_range():
    # default bucket (front plate at 40 deg), wood on steel: -0.2, -11, -31.5 deg at 1.3, 1.5,
    # 1.75 m/s; from about 1.9 m/s the lip condition already holds where the bucket enters the
    # head arc (-90 deg), so the angle cannot fall further
    angles = [lip_release_angle(PROFILE, v, 0.25, friction=0.4) for v in (1.3, 1.5, 1.75, 2.0)]
    assert all(np.diff(angles[:3]) < 0), np.degrees(angles)
    assert angles[3] <= angles[2]
    assert -math.pi / 2 <= angles[-1] < 0.0


def test_no_lip_release_while_pressed_on_the_plate_in_the_gravity_regime():
    # at 0.5 and 1.0 m/s the resultant lifts the material off the front plate before it could
    # slide out over the lip: it pours over the belt-side edge instead (gravity discharge)
    for v in (0.5, 1.0):
        assert math.isnan(lip_release_angle(PROFILE, v, 0.25, friction=0.4))


def test_frictionless_lip_release_is_earlier_than_with_friction():
    assert lip_release_angle(PROFILE, 1.5, 0.25) < lip_release_angle(PROFILE, 1.5, 0.25, 0.4)


@pytest.mark.slow
def test_dem_full_bucket_first_release_moves_earlier_with_speed_as_theory(tmp_path):
    # Brim-full buckets of the default head (front plate 40 deg), wood, seeds 0-2. Measured:
    # the first 2 % leave at -49 / -55 / -59 deg (seed means at 1.5 / 1.75 /
    # 2.0 m/s; seeds within 6 deg, the frame spacing is 3.7 deg) and half the bucket at +76 /
    # +64 / +35 deg. Theory (material on the plate at the lip, wall friction 0.4): -11 / -31 /
    # -90 deg (at 2.0 m/s the condition already holds where the bucket enters the arc). The
    # lip condition is sufficient, not necessary: a brim-full bucket's surface spills over the
    # lip before the plate condition holds, so at 1.5 m/s the DEM releases earlier than it.
    pytest.importorskip("afrlift.dem")
    from afrlift.elevator.measure import run_measurement
    sc = SceneConfig(buckets_measured=1)
    first, half, want = [], [], []
    for v in (1.5, 2.0):
        a2, a50 = [], []
        for seed in (0, 1, 2):
            # a feed fast enough that every bucket is brim-full (fill = capacity)
            req = MeasurementRequest(scene=sc, speed=v, infeed=Infeed(5.0, "m/s"), seed=seed,
                                     dem=DemNumerics(frames_per_bucket=0))
            rec = run_measurement(req, cache_dir=tmp_path)
            a2.append(rec.extra["release_angle_deg"][0])        # 2 % of the bucket has left
            a50.append(rec.extra["half_release_angle_deg"][0])  # half of it has left
        first.append(float(np.mean(a2)))
        half.append(float(np.mean(a50)))
        want.append(math.degrees(lip_release_angle(PROFILE, v, sc.pulley_radius,
                                                   friction=req.material.wall_friction)))
    assert want[1] < want[0]
    assert first[1] < first[0] - 5.0, (first, want)
    assert half[1] < half[0] - 20.0, half
    assert -90.0 < first[1] and first[0] < 0.0, first      # on the up-leg half of the head arc
    assert first[0] <= want[0] + 10.0, (first, want)
