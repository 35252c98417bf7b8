# UNET segmentation (article Table 1). Sizes (resolution, images, width, epochs) come from scale.
data:
  width: 160           # square pixels over the scene's window (0.51 x 0.97 m): 314 px/m
  height: 304
  train_images: 480
  test_images: 120
  shifted_images: 120
  test_record_fraction: 0.2
  sprites_per_material: 300
  shifted_sprites: 100
  photos: {}          # your own photos: {wood: /path/to/wood_photos, paper: ...}
  seed: 0
  train_style: training   # or shifted: train on the shifted set's style (the ceiling of transfer)
train:
  model: unet
  model_kwargs: {width: 8}
  epochs: 30
  steps: 0            # no step budget: the epochs bound the run (the laptop scale sets one)
  batch_size: 8
  lr: 1.0e-3
  lr_schedule: cosine
  patience: 10
  grad_clip: 1.0
  median_ksize: 3
  amp: auto
  device: auto
  num_threads: 2
  data_parallel: 1     # shares of each batch trained at once, one thread each (the laptop scale: 2)
  time_limit_s: 0.0
mask_source: segmenter
samples: 3
