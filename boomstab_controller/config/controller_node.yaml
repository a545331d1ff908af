# Parameters of boomstab_controller's controller_node (ControllerParams in core/params.py).
# Gains act on the estimator's physical high-passed error x_error (m) and dx_error (m/s) and give
# a valve fraction: kp in 1/m, kd in s/m. Ranges carry their sign; |*_max| is the "big" end.
# These are starting values, NOT tuned against this project's plant yet.
controller_node:
  ros__parameters:
    mode: fuzzy_pd          # - ; off | pd | fuzzy_pd (seed Section 5: fuzzy gain-scheduled PD)
    kp_min: 0.0             # 1/m ; Kp at K'p = 0. Source: feasibility.md fuzzy PD prototype (0..-100 /m)
    kp_max: -100.0          # 1/m ; Kp at K'p = 1. Source: feasibility.md best fuzzy PD (Kp -100 /m); the seed's own scheme used +100 /m and removed damping there
    kd_min: 0.0             # s/m ; Kd at K'd = 0. Source: feasibility.md fuzzy PD prototype (0..-10 s/m)
    kd_max: -10.0           # s/m ; Kd at K'd = 1. Source: feasibility.md best fuzzy PD (Kd -10 s/m); the seed's scheme used +5 s/m
    kp_fixed: 0.0           # 1/m ; mode pd. Source: feasibility.md best fixed PD names only Kd, so Kp = 0
    kd_fixed: -3.0          # s/m ; mode pd. Source: feasibility.md best fixed PD (Kd -3 s/m, high-pass 20 rad/s)
    command_headroom: 1.0   # - ; operator's 100 % -> this valve fraction, all modes and fallback. Source: seed (no headroom); feasibility.md found 0.7-0.9 gave authority (tune later)
    correction_limit: 1.0   # - ; max |correction| as valve fraction, (0, 2]. Source: reasoning: 1 = no limit beyond the valve's [-1, 1]
    stale_timeout_s: 0.005  # s ; inputs older/newer than this fall back. Source: reasoning: 5 control periods of 1 ms, ~27 deg of a 96 rad/s boom mode (feasibility.md)
