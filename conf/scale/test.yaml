# @package _global_
# Test scale: the laptop scale shrunk until every stage of +experiment=wood runs in about a
# minute on two CPU cores (the configuration the test suite runs). Keeps the article's physics,
# materials and geometry and shrinks counts only: one bucket per record, a PSD of mostly the
# two larger radii (~5x fewer spheres), a 0.5 m/s speed grid over 1.0-2.0 m/s (three records
# per context), 32 x 64 images, one epoch of the segmenter, 2 A3C workers x 3 episodes of 6 steps,
# 600 steps of the DQN baseline.
#   python -m orchestrator +experiment=wood scale=test
defaults:
  - laptop
  - _self_
progress: false
scene:
  buckets_measured: 1
psd:
  fractions: [0.55, 0.4, 0.05]
fill:
  workers: 2
vision:
  data: {width: 32, height: 64, train_images: 16, test_images: 8, shifted_images: 8,
         sprites_per_material: 12, shifted_sprites: 6}
  model_width: 4
  unet_patch_size: 1
  samples: 2
  train: {epochs: 1, amp: "off", num_threads: 1, data_parallel: 1}
reward:
  mask_pool: 1
  speed_min: 1.0
  speed_max: 2.0
rl:
  env: {speed_min: 1.0, speed_max: 2.0, speed_grid: 0.5, actions: [-0.5, 0.0, 0.5], max_steps: 6}
  a3c: {processes: 2, episodes_per_process: 3, max_steps: 6}
evaluation:
  table4: false
  training_contexts: true
  random_scenarios: 0
  sweep_step: 0.5
  random_sweep_step: 0.5
  snapshots: 2
  agreement_records: 2
  dqn_steps: 600
