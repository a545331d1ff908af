# The seed's Figure 14 command profile (Section 7): +100 % from 2 s to 5 s, 0 until 10 s,
# -100 % from 10 s to 12 s, 0 until 15 s. Nominal load, ideal transducers.
name: paper
duration_s: 15.0  # s, length of Figure 14
command:
  - {t: 0.0, u: 0.0}
  - {t: 2.0, u: 1.0}
  - {t: 5.0, u: 0.0}
  - {t: 10.0, u: -1.0}
  - {t: 12.0, u: 0.0}
mass_scale: 1.0
seed: 0
