# Figure 14's profile with the boom's equivalent inertia and gravity load scaled by 1.5
# (lighter / heavier attachment).
name: mass_1p5
duration_s: 15.0  # s
command:
  - {t: 0.0, u: 0.0}
  - {t: 2.0, u: 1.0}
  - {t: 5.0, u: 0.0}
  - {t: 10.0, u: -1.0}
  - {t: 12.0, u: 0.0}
mass_scale: 1.5
