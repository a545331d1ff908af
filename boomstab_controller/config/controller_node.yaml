# Parameters of boomstab_controller's controller_node (ControllerParams in core/params.py).
# Gains act on the estimator's physical high-passed x_error (m) and dx_error (m/s): kp in 1/m, kd in s/m.
# Interim values (17:55 UTC) picked from the authority experiments and four hand-evaluated fuzzy
# candidates (docs/tuning.md) on the plant of that time; `boomstab tune --install` replaces them.
controller_node:
  ros__parameters:
    mode: fuzzy_pd  # - ; off | pd | fuzzy_pd. Source: seed Section 5 (fuzzy gain-scheduled PD)
    kp_min: 0.0  # 1/m ; Kp at K'p = 0. Source: docs/tuning.md candidate evaluation (reductions 47/26/34/25 % overshoot, 74/87/77/66 % settling)
    kp_max: -100.0  # 1/m ; Kp at K'p = 1. Source: as kp_min; negative sign: authority experiments (positive gains diverge)
    kd_min: 0.0  # s/m ; Kd at K'd = 0. Source: as kp_min
    kd_max: -5.0  # s/m ; Kd at K'd = 1. Source: as kp_min (-10 limit-cycles after the 5 s stop at headroom 0.8)
    kp_fixed: -100.0  # 1/m ; mode pd. Source: docs/tuning.md authority table, best fixed PD (42/26/37/22 %, 74/75/64/60 %)
    kd_fixed: -3.0  # s/m ; mode pd. Source: as kp_fixed
    command_headroom: 0.8  # - ; operator 100 % -> this fraction of a valve sized up by 1/headroom (boomstab compare sizes it). Source: authority table (0.8 vs 1: +9..28 points at 2/10 s)
    correction_limit: 1.0  # - ; max |correction| as valve fraction. Source: reasoning: 1 = no limit beyond the valve's [-1, 1] (not searched)
    stale_timeout_s: 0.005  # s ; inputs older/newer than this fall back. Source: reasoning: 5 control periods of 1 ms (not searched)
