# TransUNET segmentation (article Table 1: lr 1e-4, 68 epochs).
defaults:
  - unet
  - _self_
train:
  model: transunet
  model_kwargs: {widths: [8, 16, 32], embed_dim: 64, num_heads: 4, mlp_dim: 128, decoder_width: 64, dropout: 0.0}
  epochs: 68
  lr: 1.0e-4
  lr_min: 1.0e-6
