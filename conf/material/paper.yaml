# Paper waste (AFR: shredded and crumpled paper/cardboard), as spheres. SI units.
name: paper
young: 6.7e+5         # crumpled paper is very soft; softened with the density (Y/rho as wood's)
                      # so overlaps and the Rayleigh step equal wood's
poisson: 0.3
density: 80.0         # a crumpled paper ball is mostly air: 30–100 kg/m^3 effective; this is what
                      # makes drag matter (terminal speed of a 5 mm ball ~4.5 m/s, wood ~12 m/s)
restitution: 0.25     # crumpled paper hardly bounces
friction: 0.6         # rough paper on paper
rolling_friction: 0.3 # irregular crumpled shapes roll badly
rolling_model: cdt
cohesion: 300.0       # SJKR energy density [J/m^3]: fibres hook into each other, weakly
wall_restitution: 0.25
wall_friction: 0.5    # paper on steel
wall_rolling_friction: 0.15
wall_cohesion: 100.0  # slight sticking to steel
bulk_density: 48.0    # poured packing ~0.6 x 80; paper fluff 30–100 kg/m^3
