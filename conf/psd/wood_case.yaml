# Table 4, case 1 (wood): 21 %, 17 %, 62 % of 3, 1.5, 0.5 cm radii (mass fractions).
fractions: [0.21, 0.17, 0.62]
radii: [0.03, 0.015, 0.005]
basis: mass
