# @package _global_
# Laptop scale: +experiment=wood end to end on two CPU cores. Keeps the article's radii,
# materials, geometry and physics; shrinks only counts: a periodic 13 cm slice, one bucket
# per record, the experiment's training contexts, each filled over the 0.05 m/s grid (31 records),
# 320 x 608 images (square pixels over the 0.51 x 0.97 m window, 627 px/m: the 5 mm particles
# are 3.1 px in radius), a thin UNET behind a stride-2 patch stem trained for 4800 optimizer
# steps on crops (about 9.5 minutes of two AVX2 cores, docs/vision.md), the reward on the masks
# reduced to 160 x 304, 2 A3C workers x 1000 episodes.
scene:
  slice: true
  buckets_measured: 1
fill:
  workers: 2
vision:
  # 320 x 608 through a stride-2 patch stem (the four levels run on 160 x 304) against
  # 160 x 304 without it: about the same inference and training time, shifted-set dice 0.78
  # against 0.71 on the paper experiment (docs/vision.md)
  data: {width: 320, height: 608, train_images: 800, test_images: 200, shifted_images: 150,
         sprites_per_material: 150, shifted_sprites: 60}
  model_width: 8
  # UNET channels per level: 8 at full resolution, thin deep levels. On one AVX2 core it runs
  # 27 ms a frame at 160 x 304 against 42 ms for the doubling 8-16-32-64, at the same test dice
  # (docs/vision.md); oneDNN's kernels want multiples of 8 channels.
  unet_widths: [8, 8, 16, 32]
  unet_patch_size: 2
  # beside the frame, the frame divided by its local luminance and the local contrast of its
  # logarithm: a dimmer, tinted, unevenly lit camera or another tone curve looks like the
  # training frames (docs/vision.md)
  unet_light_channels: [brightness, contrast]
  # median_ksize 0: a 3 px median erases the smallest particles it should keep (docs/vision.md).
  # The budget is 4800 optimizer steps (about 9.5 minutes on two idle AVX2
  # cores, docs/vision.md), annealed by cosine over the steps, so the same config trains
  # the same network on any machine; time_limit_s (CPU seconds per thread) is a safety cap
  # only. The learning rate stays the model group's (the article's: UNET 1e-3, TransUNET 1e-4;
  # 3e-3 gave the same dice). A UNET trains on crops, 80 % of them centred on material, 12 per
  # image and epoch (8 epochs): the discharge covers ~1 % of a frame, and whole frames spent the budget on
  # casing; twice the steps on crops of half the pixels beat 2400 steps on 192 x 320. The loss
  # is BCE + a soft-dice term (dice_weight 1): with BCE alone the network on the contrast
  # channels spent three of its eight epochs predicting no material at all. TransUNET trains on
  # whole frames (its input size is fixed). Each step's 16 crops train as two shares of 8, one
  # per core (data_parallel 2): two torch threads make this small network's step on 8 crops
  # only 1.15x faster than one, two shares at once train 1.56x the crops per second
  # (tools/bench_vision_training.py, docs/vision.md).
  crop_size: [128, 224]
  train: {epochs: 30, steps: 4800, num_threads: 2, data_parallel: 2, batch_size: 16,
          lr_schedule: cosine_steps, median_ksize: 0, time_limit_s: 1800.0, time_clock: cpu,
          patience: 10, crops_per_image: 12, crop_foreground: 0.8, dice_weight: 1.0}
reward:
  # Eq. (1) on the masks reduced to 160 x 304: the outlier removal's cost grows with the
  # pixels (docs/reward.md)
  mask_pool: 2
rl:
  # every training state is in the store after the fill, so episodes cost no simulation: train
  # as long as the seed study finds reliable (docs/control.md: 2 x 1000 episodes, 28/30)
  a3c: {processes: 2, episodes_per_process: 1000, max_grad_norm: 1.0}
evaluation:
  random_scenarios: 1
  random_sweep_step: 0.25
  agreement_records: 8
