# Operator ramps the joystick in 10 % steps every 0.1 s (a staircase ramp, 1 s to full
# command), holds, eases off and stops; the same for retraction, shorter so the boom stays
# off its end stops (retraction is faster: the annulus is smaller than the piston).
name: ramp
duration_s: 15.0  # s
command:
  - {t: 0.0, u: 0.0}
  - {t: 2.0, u: 0.1}
  - {t: 2.1, u: 0.2}
  - {t: 2.2, u: 0.3}
  - {t: 2.3, u: 0.4}
  - {t: 2.4, u: 0.5}
  - {t: 2.5, u: 0.6}
  - {t: 2.6, u: 0.7}
  - {t: 2.7, u: 0.8}
  - {t: 2.8, u: 0.9}
  - {t: 2.9, u: 1.0}
  - {t: 4.0, u: 0.5}
  - {t: 4.5, u: 0.0}
  - {t: 9.0, u: -0.2}
  - {t: 9.2, u: -0.4}
  - {t: 9.4, u: -0.6}
  - {t: 9.6, u: -0.8}
  - {t: 9.8, u: -1.0}
  - {t: 10.3, u: -0.5}
  - {t: 10.6, u: 0.0}
