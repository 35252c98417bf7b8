# Equation (1) of the article (Section 2.2.4); every constant is a config value.
eps_px: 30.0            # DBSCAN radius at 496 x 320 (scaled with the resolution)
reference_width: 496
reference_height: 320
min_samples: 5
mask_pool: 1            # masks reduced by this factor per axis before Eq. (1)
remove_outliers: true
red_threshold: 0.30     # penalty when more than 30 % of the window's material is in the red region
penalty_offset: -2.0
base_offset: -1.0
share_weight: 0.9
speed_weight: 0.1
success_reward: 2.0
success_ratio: 0.95     # success when m_o >= 0.95 m_i
speed_min: 0.5
speed_max: 2.0
# Throughput term of the success branch (belt speed and infeed control, docs/control.md):
# + throughput_weight * q, q = delivered mass flow / feed mass flow at throughput_reference m/s.
throughput_weight: 0.0    # 0: the article's Eq. (1) exactly
throughput_reference: 1.0 # feed velocity [m/s] that makes q = 1
