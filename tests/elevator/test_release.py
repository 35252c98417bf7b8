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

from afrlift.elevator import Infeed, MeasurementRequest, RunConfig, SceneConfig
from afrlift.elevator.geometry import BucketProfile
from afrlift.elevator.theory import lip_release_angle

PROFILE = BucketProfile.from_scene(SceneConfig())


def test_lip_release_angle_decreases_with_speed_in_the_centrifugal_range():
    angles = [lip_release_angle(PROFILE, v, 0.25, friction=0.4) for v in (1.25, 1.5, 1.75, 2.0)]
    assert all(np.diff(angles) < 0), np.degrees(angles)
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
    # The angle at which the first 2 % of a bucket has left is one realisation of a chaotic
    # pour: at 1.5 m/s it scattered from -46 to +30 deg over seeds 0-2 and two builds of the
    # core that differ only in round-off; at 2.0 m/s from -59 to -44. The mean of three seeds
    # is what is held to the theory.
    pytest.importorskip("afrlift.dem")
    from afrlift.elevator.measure import run_measurement
    sc = SceneConfig(buckets_measured=1)
    got, want = [], []
    for v in (1.5, 2.0):
        angles = []
        for seed in (0, 1, 2):
            # a feed fast enough that every bucket is brim-full (fill = capacity)
            req = MeasurementRequest(scene=sc, speed=v, infeed=Infeed(5.0, "m/s"), seed=seed,
                                     run=RunConfig(frames_per_bucket=0))
            rec = run_measurement(req, cache_dir=tmp_path)
            angles.append(rec.extra["release_angle_deg"][0])  # 2 % of the bucket's mass has left
        got.append(float(np.mean(angles)))
        want.append(math.degrees(lip_release_angle(PROFILE, v, sc.pulley_radius,
                                                   friction=req.material.wall_friction)))
    assert got[1] < got[0] - 10.0, (got, want)
    assert np.allclose(got, want, atol=15.0), (got, want)
