"""Head mode (pre-settled fills entering below the head) agrees with full mode (buckets filled
by the feed at the boot and carried up) on the outlet share, within 5 percentage points."""
import dataclasses

import pytest

pytest.importorskip("afrlift.dem")

from afrlift.elevator import MeasurementRequest, RunConfig, SceneConfig  # noqa: E402
from afrlift.elevator.measure import run_measurement  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("speed", [1.0, 1.5])
def test_full_and_head_mode_outlet_shares_agree(speed, tmp_path):
    head = SceneConfig(buckets_measured=3, elevator_height=1.0)
    full = dataclasses.replace(head, mode="full")
    run = RunConfig(frames_per_bucket=0)
    rh = run_measurement(MeasurementRequest(scene=head, speed=speed, run=run), cache_dir=tmp_path)
    rf = run_measurement(MeasurementRequest(scene=full, speed=speed, run=run), cache_dir=tmp_path)
    assert rf.inlet_mass.min() > 0.5 * rh.inlet_mass.mean()
    assert abs(rf.outlet_share - rh.outlet_share) <= 0.05, (rf.outlet_share, rh.outlet_share)
