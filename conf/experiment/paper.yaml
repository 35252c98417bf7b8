# @package _global_
# The article's paper study (Case 2): paper waste, PSD 43/5/52 %, Table 4 (paper).
#   python -m orchestrator +experiment=paper
# The agent trains on five paper PSDs (experiment control's set), none within 0.11 of Table 4's
# 43/5/52, so both Table 4 and the random scenario (>= rl.contexts.min_distance from every
# training PSD) are states the agent has not seen.
experiment_name: paper
defaults:
  - override /psd: paper_case
rl:
  contexts:
    materials: [paper]
    psds: [[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.1, 0.2, 0.7], [0.5, 0.5, 0.0], [0.0, 0.45, 0.55]]
    min_distance: 0.1
