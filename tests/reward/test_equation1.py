"""Equation (1) at each branch, by hand, from numbers and from masks."""
import numpy as np
import pytest
from reward_fixtures import GEOMETRY

from afrlift.reward import (PENALTY, SHAPED, SUCCESS, RewardConfig, equation1, frame_reward,
                            regions_for_mask, state_reward)

CFG = RewardConfig()


def test_success_branch_when_outlet_reaches_95_percent_of_inlet():
    assert equation1(0.1, 0.9, 1.0, m_i=2.0, m_o=1.9) == (2.0, SUCCESS)  # 1.9 = 0.95 * 2.0
    r, b = equation1(0.1, 0.9, 1.0, m_i=2.0, m_o=1.89)
    assert b == PENALTY and r == pytest.approx(-2.0 + 0.1)


def test_penalty_branch_is_minus_two_plus_share():
    r, b = equation1(share=0.6, red_fraction=0.4, speed=1.0, m_i=2.0, m_o=0.5)
    assert b == PENALTY and r == pytest.approx(-1.4)


def test_shaped_branch_at_exactly_30_percent_red():
    # not "more than 30 %": -1 + 0.9*0.7 + 0.1*(1 - (1.25-0.5)/1.5) = -1 + 0.63 + 0.05
    r, b = equation1(share=0.7, red_fraction=0.3, speed=1.25, m_i=2.0, m_o=0.5)
    assert b == SHAPED and r == pytest.approx(-0.32)


def test_shaped_branch_speed_term_at_range_ends():
    assert equation1(1.0, 0.0, 0.5, 1.0, 0.0)[0] == pytest.approx(-1 + 0.9 + 0.1)
    assert equation1(1.0, 0.0, 2.0, 1.0, 0.0)[0] == pytest.approx(-1 + 0.9)


def test_no_inlet_mass_is_never_success():
    assert equation1(1.0, 0.0, 1.0, m_i=0.0, m_o=0.0)[1] == SHAPED


def block_mask(red_px_rows=10, out_px_rows=30):
    """At 200 x 100 px: window cols 20..180 rows 10..90; red cols 20..80 rows 60..90."""
    m = np.zeros((100, 200), bool)
    m[90 - red_px_rows:90, 30:70] = True        # 40 px wide, inside red
    m[20:20 + out_px_rows, 100:140] = True      # 40 px wide, outside red, inside window
    m[0:5, 0:5] = True                          # outside the window: not counted
    return m


def test_reward_from_a_mask_counts_window_pixels_outside_the_red_region():
    regions = regions_for_mask(GEOMETRY, (100, 200))
    t = frame_reward(block_mask(10, 30), regions, speed=1.25, m_i=2.0, m_o=1.0)
    assert (t.window_px, t.red_px) == (1600, 400)
    assert t.share == pytest.approx(0.75) and t.branch == SHAPED
    assert t.reward == pytest.approx(-1 + 0.9 * 0.75 + 0.1 * 0.5)
    t = frame_reward(block_mask(30, 10), regions, speed=1.25, m_i=2.0, m_o=1.0)
    assert t.share == pytest.approx(0.25) and t.branch == PENALTY
    assert t.reward == pytest.approx(-1.75)


def test_isolated_outlier_pixels_do_not_count():
    regions = regions_for_mask(GEOMETRY, (100, 200))
    m = block_mask(10, 30)
    specks = [(15, 175), (40, 60), (85, 170), (70, 160)]  # > eps (10.7 px) from the blocks
    for r, c in specks:
        m[r, c] = True
    t = frame_reward(m, regions, 1.25, 2.0, 1.0)
    assert t.outlier_px == 4  # the four specks; the 5 x 5 corner block is dense enough to stay
    assert (t.window_px, t.red_px) == (1600, 400)
    raw = frame_reward(m, regions, 1.25, 2.0, 1.0, RewardConfig(remove_outliers=False))
    assert raw.window_px == 1604 and raw.outlier_px == 0


def test_state_reward_pools_pixels_over_frames():
    t = state_reward([block_mask(10, 30), block_mask(30, 10)], GEOMETRY, 1.25, 2.0, 1.0)
    assert t.n_frames == 2 and (t.window_px, t.red_px) == (3200, 1600)
    assert t.share == pytest.approx(0.5) and t.branch == PENALTY


def test_empty_window_gives_zero_share_in_the_shaped_branch():
    t = state_reward([np.zeros((100, 200), bool)], GEOMETRY, 0.5, 2.0, 1.0)
    assert t.empty and t.share == 0.0 and t.branch == SHAPED
    assert t.reward == pytest.approx(-1 + 0.1)


def test_every_constant_is_a_config_value():
    cfg = RewardConfig(red_threshold=0.5, penalty_offset=-3.0, base_offset=-0.5,
                       share_weight=1.0, speed_weight=0.0, success_reward=5.0, success_ratio=0.8)
    assert equation1(0.6, 0.4, 1.0, 1.0, 0.0, cfg) == (pytest.approx(0.1), SHAPED)
    assert equation1(0.4, 0.6, 1.0, 1.0, 0.0, cfg) == (pytest.approx(-2.6), PENALTY)
    assert equation1(0.4, 0.6, 1.0, 1.0, 0.8, cfg) == (5.0, SUCCESS)


def test_eps_scales_with_resolution():
    assert CFG.eps_for(496, 320) == pytest.approx(30.0)
    assert CFG.eps_for(248, 160) == pytest.approx(15.0)


@pytest.mark.parametrize("key,value", [("red_threshold", 1.5), ("success_ratio", 0.0),
                                       ("eps_px", -3.0), ("speed_max", 0.4), ("min_samples", 0),
                                       ("mask_pool", 0)])
def test_bad_config_values_name_key_value_and_range(key, value):
    with pytest.raises(ValueError, match=f"{key}' = {value}"):
        RewardConfig(**{key: value})


def test_unknown_config_key_is_rejected():
    with pytest.raises(ValueError, match="unknown key"):
        RewardConfig.from_dict({"red_treshold": 0.3})


def test_mask_shape_mismatch_is_an_error():
    with pytest.raises(ValueError, match="masks\\[1\\]"):
        state_reward([np.zeros((100, 200), bool), np.zeros((50, 100), bool)], GEOMETRY, 1, 1, 1)


def test_a_mask_at_twice_the_resolution_reduced_by_two_gives_the_base_resolution_reward():
    # each pixel of the 200 x 100 block mask becomes a 2 x 2 block at 400 x 200; reduced by 2
    # it is the same mask again, with the same regions and eps, so the same counts and reward
    base = block_mask(10, 30)
    for r, c in [(15, 175), (40, 60)]:          # two specks the outlier removal takes out
        base[r, c] = True
    fine = np.kron(base, np.ones((2, 2), bool))
    t1 = frame_reward(base, regions_for_mask(GEOMETRY, base.shape), 1.25, 2.0, 1.0)
    t2 = frame_reward(fine, regions_for_mask(GEOMETRY, fine.shape), 1.25, 2.0, 1.0,
                      RewardConfig(mask_pool=2))
    assert (t2.window_px, t2.red_px, t2.outlier_px) == (t1.window_px, t1.red_px, t1.outlier_px) == (1600, 400, 2)
    assert t2.reward == t1.reward and t2.branch == t1.branch


def test_reduce_mask_keeps_a_pixel_where_at_least_half_its_block_is_material():
    from afrlift.reward.window import PixelBox, RewardRegions, reduce_mask, reduce_regions
    m = np.zeros((5, 5), bool)
    m[0, 0] = m[0, 1] = True                    # 2 of 4: material
    m[2, 2] = True                              # 1 of 4: not
    m[4, 2] = m[4, 3] = True                    # an edge block, 2 of its 2 real pixels: material
    m[4, 4] = True                              # the corner block, 1 real pixel of 4: not
    assert reduce_mask(m, 2).tolist() == [[True, False, False], [False, False, False],
                                          [False, True, False]]
    r = reduce_regions(RewardRegions(PixelBox(1, 5, 0, 3), PixelBox(1, 2, 2, 3), 5, 5), 2)
    assert (r.window, r.red, r.width, r.height) == (PixelBox(0, 3, 0, 2), PixelBox(0, 1, 1, 2), 3, 3)
