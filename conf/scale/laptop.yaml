# @package _global_
# Laptop scale: +experiment=wood end to end on two CPU cores. Keeps the article's radii,
# materials, geometry and physics; shrinks only counts: a periodic 13 cm slice, one bucket
# per record, one training context (so the fill is one sweep of the 0.05 m/s grid: 31 records),
# 160 x 96 images, a width-8 UNET, 2 A3C workers.
scene:
  slice: true
  buckets_measured: 1
fill:
  workers: 2
vision:
  data: {width: 160, height: 96, train_images: 480, test_images: 120, shifted_images: 120,
         sprites_per_material: 150, shifted_sprites: 60}
  model_width: 8
  train: {epochs: 12, num_threads: 2, time_limit_s: 150.0, patience: 10}
rl:
  a3c: {processes: 2, episodes_per_process: 150}
evaluation:
  random_scenarios: 1
  random_sweep_step: 0.25
  agreement_records: 8
