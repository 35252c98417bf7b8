# @package _global_
# Full-size smoke test: every code path of scale=full with tiny counts, on two CPU cores in
# minutes. Full size: the elevator in full mode (buckets filled at the boot by the feed) over
# the whole 0.30 m bucket width with front and back walls; frames at scale=full's pixel count
# (288 x 544) rendered, trained and segmented whole (no crops); the full UNET (width 64,
# 31 037 633 parameters) with the article's median filter; 10 A3C worker processes.
# Tiny counts: one bucket per record and a two-speed grid, 1.5 and 2.0 m/s (two records: the
# fast end, where a full-mode record is cheapest), a few images, one epoch, one episode per A3C
# process, one evaluation scenario.
#   python -m orchestrator +experiment=wood scale=full_smoke
defaults:
  - override /scene: elevator_full_width
scene:
  mode: full
  buckets_measured: 1
fill:
  workers: 2
  train_grid: true
vision:
  data: {width: 288, height: 544, train_images: 6, test_images: 2, shifted_images: 2,
         sprites_per_material: 12, shifted_sprites: 6}
  model_width: 64
  samples: 2
  # batch 2: a width-64 UNET's activations at 288 x 544 take about 1 GB per image in training
  train: {epochs: 1, num_threads: 2, batch_size: 2, time_limit_s: 0.0, patience: 10}
rl:
  a3c: {processes: 10, episodes_per_process: 1}
  env: {speed_min: 1.5, speed_max: 2.0, speed_grid: 0.5, actions: [-0.5, 0.0, 0.5]}
reward:
  speed_min: 1.5
  speed_max: 2.0
evaluation:
  table4: false
  training_contexts: true
  random_scenarios: 0
  sweep_step: 0.5
  random_sweep_step: 0.5
  snapshots: 2
  agreement_records: 2
