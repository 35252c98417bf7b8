# Full mode: buckets filled at the boot by the feed and carried up the whole elevator (checks head mode).
mode: full
slice: true
slice_width: 0.13
bucket_width: 0.3
pulley_radius: 0.25
bucket_projection: 0.14
bucket_depth: 0.16
bucket_bottom: 0.06
front_lip_angle: 40.0
pitch: 0.3
belt_plate: 0.075
acceleration: 1.0
casing_clearance: 0.05
lip_clearance: 0.02
lip_height: -0.3
chute_width: 0.15
hood_clearance: 0.08
fallback_level: -0.45
chute_sink_drop: 0.1
head_entry: 0.05
lower_loop: 0.55
elevator_height: 1.5
feed_height: 0.35
feed_opening: 0.05
# plexiglass window (x_min, x_max, z_min, z_max) [m]: lip side to the hood's front wall (x 0.56),
# top of the pulley to below the lip; 0.51 x 0.97 m, imaged with square pixels (320 x 608 px at laptop scale)
window:
- 0.05
- 0.56
- -0.55
- 0.42
reward_height: 0.3
reward_reach: 0.25
buckets_measured: 3
air_density: 1.2
air_viscosity: 1.8e-05

