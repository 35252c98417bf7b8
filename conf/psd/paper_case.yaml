# Table 4, case 2 (paper): 43 %, 5 %, 52 % of 3, 1.5, 0.5 cm radii (mass fractions).
fractions: [0.43, 0.05, 0.52]
radii: [0.03, 0.015, 0.005]
basis: mass
