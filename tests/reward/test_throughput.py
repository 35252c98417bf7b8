"""The throughput term of Eq. (1)'s success branch and the delivered mass flow, by hand."""
import numpy as np
import pytest
from reward_fixtures import GEOMETRY

from afrlift.elevator import Infeed, MaterialConfig, SceneConfig
from afrlift.elevator.record import RunRecord
from afrlift.elevator.request import MeasurementRequest
from afrlift.elevator.throughput import delivered_mass_flow, feed_mass_flow
from afrlift.reward import PENALTY, SHAPED, SUCCESS, RewardConfig, equation1
from afrlift.reward.equation1 import record_reward


def _record(m_o: float, m_i: float = 1.0, speed: float = 1.2, infeed: float = 0.5) -> RunRecord:
    req = MeasurementRequest(scene=SceneConfig(), material=MaterialConfig(),
                             infeed=Infeed(infeed, "m/s"), speed=speed)
    return RunRecord(speed=speed, inlet_mass=np.array([m_i]), outlet_mass=np.array([m_o]),
                     fallback_mass=np.array([m_i - m_o]), hood_mass=np.zeros(1), frames=[],
                     window=GEOMETRY, config=req.to_dict(), key="hand")


def test_delivered_and_feed_mass_flow_by_hand():
    sc, mat = SceneConfig(), MaterialConfig()
    rec = _record(m_o=0.39, speed=1.2)
    # 0.39 kg per bucket in the slice, v / pitch buckets per second, scaled to the full width
    assert delivered_mass_flow(rec) == pytest.approx(0.39 * 1.2 / sc.pitch * sc.bucket_width / sc.width)
    assert feed_mass_flow(rec) == pytest.approx(mat.bulk_density * 0.5 * sc.feed_opening * sc.bucket_width)
    assert feed_mass_flow(rec, 1.0) == pytest.approx(2 * feed_mass_flow(rec))
    hand = RunRecord(speed=1.0, inlet_mass=np.ones(1), outlet_mass=np.ones(1), fallback_mass=np.zeros(1),
                     hood_mass=np.zeros(1), frames=[], window=GEOMETRY, config={"fixture": 1})
    with pytest.raises(ValueError, match="measurement request"):
        delivered_mass_flow(hand)


def test_default_weight_keeps_the_articles_equation():
    assert RewardConfig().throughput_weight == 0.0
    assert equation1(0.1, 0.9, 1.0, m_i=2.0, m_o=1.9, throughput=0.8) == (2.0, SUCCESS)
    t = record_reward(_record(m_o=0.99), [], RewardConfig())
    assert t.branch == SUCCESS and t.reward == 2.0 and t.mass_flow > 0 and t.throughput > 0


def test_throughput_term_ranks_feasible_points_by_delivered_flow():
    cfg = RewardConfig(throughput_weight=1.5)
    assert equation1(0.5, 0.5, 1.0, 2.0, 1.9, cfg, throughput=0.4) == (pytest.approx(2.0 + 1.5 * 0.4), SUCCESS)
    # an infeasible point is never paid for throughput: Eq. (1) as the article's
    r, b = equation1(0.6, 0.4, 1.0, 2.0, 0.5, cfg, throughput=0.9)
    assert b == PENALTY and r == pytest.approx(-1.4)
    r, b = equation1(0.7, 0.3, 1.25, 2.0, 0.5, cfg, throughput=0.9)
    assert b == SHAPED and r == pytest.approx(-0.32)
    # q from the record: delivered flow over the feed flow at throughput_reference (1 m/s)
    low = record_reward(_record(m_o=0.98, infeed=0.25), [], cfg)
    high = record_reward(_record(m_o=1.96, m_i=2.0, infeed=0.5), [], cfg)
    assert low.throughput == pytest.approx(low.mass_flow / feed_mass_flow(_record(0.98), 1.0))
    assert high.throughput == pytest.approx(2 * low.throughput) and high.reward > low.reward > 2.0
    with pytest.raises(ValueError, match="throughput_weight"):
        RewardConfig(throughput_weight=-1.0)
    with pytest.raises(ValueError, match="throughput_reference"):
        RewardConfig(throughput_reference=0.0)
    hand = RunRecord(speed=1.0, inlet_mass=np.ones(1), outlet_mass=np.ones(1), fallback_mass=np.zeros(1),
                     hood_mass=np.zeros(1), frames=[], window=GEOMETRY, config={"fixture": 1})
    assert record_reward(hand, [], RewardConfig()).mass_flow is None
    with pytest.raises(ValueError, match="measurement request"):
        record_reward(hand, [], cfg)
