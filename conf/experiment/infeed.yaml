# @package _global_
# Belt speed and infeed rate (the article's Section 5 outlook): the agent changes both, five
# speed steps x {-0.25, 0, +0.25} m/s of infeed over 0.5-1.0 m/s (the article's 0.5 m/s feed
# up to twice it), and is paid for the mass it delivers into the chute while m_o >= 0.95 m_i
# (reward.throughput_weight). It trains on 16 PSDs of each material over the whole speed x
# infeed grid, and plays Table 4's cases and 20 seeded random scenarios (PSDs held out from
# training, starting at the 0.5 m/s feed) beside a 2-D brute-force sweep and a 2-D pattern
# search over the same grid (docs/control.md, "Belt speed and infeed rate").
#   python -m orchestrator +experiment=infeed
experiment_name: infeed
defaults:
  - override /psd: uniform
# The reward sees the compositor's ground-truth masks and no segmenter is trained: a feasible
# state's reward (+2 + the throughput term) comes from the record's masses alone, the masks
# shape only the infeasible branches, and the segmenter is the subject of experiments wood and
# paper. That keeps the experiment to the fill, A3C and the evaluation.
stages: [fill, a3c, evaluate, report]
vision:
  mask_source: truth
reward:
  # the throughput term pays up to 3 a step beside the +2 of feasibility, so that a higher
  # feasible feed is worth clearly more than holding a feasible 0.5 m/s feed
  throughput_weight: 3.0
  speed_min: 0.8
rl:
  env:
    # 0.8-2.0 m/s on a 0.3 m/s grid (0.8, 1.1, 1.4, 1.7, 2.0) x 3 infeed rates: 15 states per
    # context, so the fill is 32 training contexts x 15 + 22 scenario sweeps x 15 = 810 records,
    # and the agent moves on the sweep's own grid (every state it can reach, the sweep scores).
    # 0.5 m/s (gravity discharge, where the material falls back) is left out: its full buckets
    # are the costliest records of the range.
    speed_min: 0.8
    speed_grid: 0.3
    actions: [-0.6, -0.3, 0.0, 0.3, 0.6]
    infeed_actions: [-0.25, 0.0, 0.25]
    infeed_rate_min: 0.5
    infeed_rate_max: 1.0
    infeed_rate_grid: 0.25
    end_at_success: false
    # a setpoint change costs 0.1 (against >= 2 for any feasible step, and the throughput
    # term q in [0, 1]): holding the best feasible point pays more than circling among them
    change_cost: 0.1
    # the observation carries the outlet share the camera measures at the current setpoint
    # (7 entries): a policy told only the PSD maps it to a setpoint blind, and holds one that
    # fails for a PSD between two it trained on; with the share it can see the failure
    # (docs/control.md, "Why these settings")
    observe_outcome: true
  contexts:
    materials: [wood, paper]
    # the policy maps a PSD (and the share it measures) to its operating point, so it must
    # have seen PSDs all over the simplex: three of experiment control's (coarse,
    # fine, fine-heavy without coarse), then 13 more by farthest-point sampling of the 5 % grid
    # among the PSDs >= 0.1 (largest fraction difference) from every evaluation PSD, so the 20
    # random scenarios stay the draws of the three: the three corners' neighbourhood, an even
    # mix and the mixes without middle (seven), then the next six of the same sampling (with ten
    # a policy had seen too few fine-wood PSDs, docs/control.md)
    psds: [[0.6, 0.2, 0.2], [0.1, 0.2, 0.7], [0.0, 0.45, 0.55], [0.0, 1.0, 0.0], [0.4, 0.6, 0.0],
           [0.0, 0.0, 1.0], [0.05, 0.7, 0.25], [0.3, 0.35, 0.35], [0.55, 0.0, 0.45], [0.8, 0.0, 0.2],
           [0.2, 0.8, 0.0], [0.25, 0.0, 0.75], [0.7, 0.3, 0.0], [0.0, 0.6, 0.4], [0.0, 0.85, 0.15],
           [0.2, 0.3, 0.5]]
    min_distance: 0.1
  # 15 actions and 25 paid steps an episode: the 1-D experiments' entropy bonus (0.3) keeps
  # this policy near uniform; 0.03, and 2 x 20 000 episodes (1e6 steps, all served from the
  # store), until the return levels off
  # returns of up to ~125 make the critic's loss (~30) dwarf the policy's (~2) in the clipped
  # shared gradient; value_coef 0.05 gives the policy its share.
  # gamma 0.9, not Table 2's 0.99: an episode is truncated (not ended) after 25 steps, so the
  # critic learns a state's bootstrapped value r / (1 - gamma), ~500 at 0.99 for the ~5 that a
  # feasible step pays. Adam takes thousands of updates to lift it there, and meanwhile every
  # sampled action's advantage is large and positive: the policy turns deterministic on what it
  # sampled first (four trainings of six at 0.99, mostly a +-0.3 m/s circle at the 1.0 m/s
  # feed). At 0.9 the value is ~50, a horizon of ~10 steps for at most 6 moves across the grid.
  # The greedy policy still changes from one snapshot to the next: a snapshot every 2000
  # episodes, and the evaluation plays the one that scores best greedily on the training
  # contexts (afrlift.control.selection), of three trainings (seeds 0, 1, 2)
  a3c: {episodes_per_process: 20000, entropy_coef: 0.03, max_grad_norm: 1.0, value_coef: 0.05,
        gamma: 0.9, snapshot_every: 2000, trainings: 3}
evaluation:
  table4: true
  random_scenarios: 20
  sweep_step: 0.3
  random_sweep_step: 0.3
  # the DQN baseline plays the belt-speed greedy loop: not this two-action run
  dqn_steps: 0
