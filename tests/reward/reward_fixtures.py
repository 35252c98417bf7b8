"""Hand-made geometry and masks for the reward tests (not simulation output)."""
from afrlift.elevator.frames import WindowGeometry

# 1.0 m x 0.5 m window; at 200 x 100 px that is 200 px/m both ways.
GEOMETRY = WindowGeometry(x_min=0.0, x_max=1.0, z_min=0.0, z_max=0.5, lip_x=0.4, lip_z=0.2,
                          reward_window=(0.1, 0.9, 0.05, 0.45),
                          fallback_region=(0.1, 0.4, 0.05, 0.2))
