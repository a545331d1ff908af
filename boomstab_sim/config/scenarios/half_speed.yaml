# Figure 14's timing at half command: +50 % from 2 s to 5 s, -50 % from 10 s to 12 s.
name: half_speed
duration_s: 15.0  # s
command:
  - {t: 0.0, u: 0.0}
  - {t: 2.0, u: 0.5}
  - {t: 5.0, u: 0.0}
  - {t: 10.0, u: -0.5}
  - {t: 12.0, u: 0.0}
