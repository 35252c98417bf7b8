# Appendix A: equal proportions (mass fractions) of 3 cm, 1.5 cm and 0.5 cm radii.
fractions: [0.3333333333333333, 0.3333333333333333, 0.3333333333333334]
radii: [0.03, 0.015, 0.005]
basis: mass
