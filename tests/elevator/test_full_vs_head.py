"""Head mode (pre-settled fills entering below the head) agrees with full mode (buckets filled
by the feed at the boot and carried up) on the outlet share, within 5 percentage points.

The speeds are where the outcome is a property of the elevator, not of one trajectory: at
0.8 m/s (about 0.89 thrown into the chute) and 1.0 m/s (about 0.99), three seeds of each mode
agree within 0.015. Between 1.5 and 2.0 m/s the share of 3 buckets moves by +-0.07 from seed to
seed (measured: head 0.53/0.68/0.66, full 0.63/0.52/0.58 at 1.5 m/s), so one run there would
test rounding, not physics."""
import dataclasses

import pytest

pytest.importorskip("afrlift.dem")

from afrlift.elevator import DemNumerics, MeasurementRequest, SceneConfig  # noqa: E402
from afrlift.elevator.measure import run_measurement  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("speed", [0.8, 1.0])
def test_full_and_head_mode_outlet_shares_agree(speed, tmp_path):
    head = SceneConfig(buckets_measured=3, elevator_height=1.0)
    full = dataclasses.replace(head, mode="full")
    run = DemNumerics(frames_per_bucket=0)
    rh = run_measurement(MeasurementRequest(scene=head, speed=speed, dem=run), cache_dir=tmp_path)
    rf = run_measurement(MeasurementRequest(scene=full, speed=speed, dem=run), cache_dir=tmp_path)
    assert rf.inlet_mass.min() > 0.5 * rh.inlet_mass.mean()
    assert abs(rf.outlet_share - rh.outlet_share) <= 0.05, (rf.outlet_share, rh.outlet_share)
