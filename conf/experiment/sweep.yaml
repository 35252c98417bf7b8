# @package _global_
# Appendix A: one material with equal proportions of the three radii over the speed range
# (Figs. A1/A2; m_i, m_o and the window share outside the red region).
#   python -m orchestrator +experiment=sweep                       (wood, Fig. A1)
#   python -m orchestrator +experiment=sweep sweep.material=paper  (Fig. A2)
experiment_name: sweep
defaults:
  - override /psd: uniform
stages: [fill, sweep, report]
metric: best_outlet_share
vision:
  mask_source: truth
sweep:
  material: wood
  speeds: [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
