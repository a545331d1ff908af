# Parameters of boomstab_controller's controller_node (ControllerParams in core/params.py).
# Gains act on the estimator's physical high-passed x_error (m) and dx_error (m/s): kp in 1/m, kd in s/m.
# Written by `boomstab tune` (boomstab_bringup/tuning.py, docs/tuning.md):
#   2026-12-13 18:29 UTC: boomstab tune --mode both --budget-s 1080 on paper.yaml
#   plant parameters: shipped plant_node.yaml
#   fuzzy_pd: 120 candidates, 1127 s, best cost -30.51
#   pd: 50 candidates, 442 s, best cost -27.43
controller_node:
  ros__parameters:
    mode: fuzzy_pd  # - ; off | pd | fuzzy_pd. Source: seed Section 5 (fuzzy gain-scheduled PD)
    kp_min: -28.125  # 1/m ; Kp at K'p = 0. Source: boomstab tune --mode fuzzy_pd (cost -30.51; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/26/11/23 %, settling 57/91/26/87 %)
    kp_max: -100.0  # 1/m ; Kp at K'p = 1. Source: boomstab tune --mode fuzzy_pd (cost -30.51; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/26/11/23 %, settling 57/91/26/87 %)
    kd_min: 0.0  # s/m ; Kd at K'd = 0. Source: boomstab tune --mode fuzzy_pd (cost -30.51; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/26/11/23 %, settling 57/91/26/87 %)
    kd_max: -6.25  # s/m ; Kd at K'd = 1. Source: boomstab tune --mode fuzzy_pd (cost -30.51; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/26/11/23 %, settling 57/91/26/87 %)
    kp_fixed: -106.25  # 1/m ; mode pd. Source: boomstab tune --mode pd (cost -27.43; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/29/9/17 %, settling 58/91/21/93 %)
    kd_fixed: -4.125  # s/m ; mode pd. Source: boomstab tune --mode pd (cost -27.43; reductions vs off on the same valve at 2/5/10/12 s: overshoot 14/29/9/17 %, settling 58/91/21/93 %)
    command_headroom: 0.8  # - ; operator 100 % -> this fraction of a valve sized up by 1/headroom (boomstab compare/tune size it, docs/tuning.md). Source: boomstab tune, both modes on one valve (fuzzy_pd search, cost -30.51)
    correction_limit: 1.0  # - ; max |correction| as valve fraction. Source: reasoning: 1 = no limit beyond the valve range (not searched in this run; a limit of 0.15-0.3 did not help, docs/tuning.md)
    stale_timeout_s: 0.005  # s ; inputs older/newer than this fall back. Source: reasoning: 5 control periods of 1 ms (not searched)
