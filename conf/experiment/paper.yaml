# @package _global_
# The article's paper study (Case 2): paper waste, PSD 43/5/52 %, Table 4 (paper).
#   python -m orchestrator +experiment=paper
experiment_name: paper
defaults:
  - override /psd: paper_case
rl:
  contexts: {materials: [paper]}
