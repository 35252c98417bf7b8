# @package _global_
# Full scale: the article's sizes. Table 1 (3380 + 820 images, UNET width 64,
# 30 epochs), Table 2 (10 processes x 22 episodes x 25 steps), 5 buckets over the full bucket
# width with front and back walls, PSDs drawn on a 1 % grid (Table 4's held out), 20 random
# evaluation scenarios with full sweeps. Needs a GPU for the segmenter and many cores (or a
# cluster: hydra/launcher=slurm) for the DEM. Images: the article's pixel count (496 x 320 =
# 158 720 px) with square pixels over the window, which is taller than wide (0.51 x 0.97 m):
# 288 x 544 px = 156 672 px, 565 px/m.
defaults:
  - override /scene: elevator_full_width
fill:
  workers: 16
  train_grid: true
  sampled_contexts: 24     # Dirichlet contexts filled over the grid: the dataset's records
vision:
  data: {width: 288, height: 544, train_images: 3380, test_images: 820, shifted_images: 820,
         sprites_per_material: 500, shifted_sprites: 170}
  model_width: 64
  train: {epochs: 30, num_threads: 16, time_limit_s: 0.0}
rl:
  a3c: {processes: 10, episodes_per_process: 22}
  contexts: {kind: dirichlet}
evaluation:
  random_scenarios: 20
  random_sweep_step: 0.05
  agreement_records: 40
