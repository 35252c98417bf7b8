# @package _global_
# The article's wood study (Case 1): dataset, segmentation, A3C, evaluation, Table 4 (wood).
#   python -m orchestrator +experiment=wood
# The agent trains on five wood PSDs (experiment control's set), none within 0.11 of Table 4's
# 21/17/62, so both Table 4 and the random scenario (>= rl.contexts.min_distance from every
# training PSD) are states the agent has not seen: a policy fitted to one PSD does not carry to
# another (trained on Table 4's PSD alone, it cycled between 0.5 and 0.75 m/s on wood 40/59/1).
experiment_name: wood
defaults:
  - override /psd: wood_case
rl:
  contexts:
    materials: [wood]
    psds: [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.1, 0.2, 0.7], [0.5, 0.5, 0.0], [0.0, 0.45, 0.55]]
    min_distance: 0.1
