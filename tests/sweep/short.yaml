# A short profile for the sweep tests: one start (+100 % from 0.05 s) and one stop (0.6 s),
# each held >= 0.5 s so both are scored events (lab/objective.py MIN_HOLD_S); 1.1 s of plant.
name: sweep_short
duration_s: 1.1  # s
command:
  - {t: 0.0, u: 0.0}
  - {t: 0.05, u: 1.0}
  - {t: 0.6, u: 0.0}
mass_scale: 1.0
seed: 0
