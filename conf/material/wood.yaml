# Wood chips (AFR), as spheres. SI units; LIGGGHTS meaning (hertz / tangential history /
# rolling_friction cdt). Walls are steel.
name: wood
young: 5.0e+6         # DEM-soft Young's modulus (real wood ~1e10): the usual DEM softening, as in the
                      # LIGGGHTS comparison case; Rayleigh step of a 5 mm sphere ~3e-4 s
poisson: 0.3          # wood, typical 0.3–0.4
density: 600.0        # chips of softwood at moderate moisture: 450 dry … 900 wet kg/m^3
restitution: 0.4      # chip–chip impacts are lossy; DEM calibrations of wood chips use 0.3–0.5
friction: 0.5         # chip–chip sliding, 0.4–0.6 in calibrations
rolling_friction: 0.2 # stands in for the flat, elongated chip shape that does not roll
rolling_model: cdt
cohesion: 0.0         # dry chips are free flowing
wall_restitution: 0.4 # chip on steel
wall_friction: 0.4    # wood on steel, 0.3–0.5
wall_rolling_friction: 0.1
wall_cohesion: 0.0
bulk_density: 360.0   # poured packing of these spheres (~0.6 x 600); real chips 250–350 kg/m^3
