# @package _global_
# The article's wood study (Case 1): dataset, segmentation, A3C, evaluation, Table 4 (wood).
#   python -m orchestrator +experiment=wood
experiment_name: wood
defaults:
  - override /psd: wood_case
rl:
  contexts: {materials: [wood]}
