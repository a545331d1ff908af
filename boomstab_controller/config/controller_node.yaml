# Parameters of boomstab_controller's controller_node (ControllerParams in core/params.py).
# Gains act on the estimator's physical high-passed x_error (m) and dx_error (m/s): kp in 1/m, kd in s/m.
# Written by `boomstab tune` (boomstab_bringup/tuning.py, docs/tuning.md):
#   2026-12-13 19:21 UTC: boomstab tune --mode both --budget-s 330 --refine-only --keep-estimator --start /tmp/tune/final/tune/best.json --start /tmp/tune/t3/best.json on paper.yaml
#   plant parameters: shipped plant_node.yaml
#   fuzzy_pd: 129 candidates, 342 s, best cost 17.27
#   pd: 21 candidates, 47 s, best cost 16.81
# Key /**/controller_node: any namespace (rcl reads a bare key as the root one).
/**/controller_node:
  ros__parameters:
    mode: fuzzy_pd  # - ; off | pd | fuzzy_pd. Source: seed Section 5 (fuzzy gain-scheduled PD)
    kp_min: -100.0  # 1/m ; Kp at K'p = 0. Source: boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    kp_max: -100.0  # 1/m ; Kp at K'p = 1. Source: boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    kd_min: -2.07812  # s/m ; Kd at K'd = 0. Source: boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    kd_max: -4.75  # s/m ; Kd at K'd = 1. Source: boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    kp_fixed: -106.25  # 1/m ; mode pd. Source: boomstab tune --mode pd (cost 16.81; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/34/10/17 %, settling 57/90/16/93 %)
    kd_fixed: -4.125  # s/m ; mode pd. Source: boomstab tune --mode pd (cost 16.81; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/34/10/17 %, settling 57/90/16/93 %)
    command_headroom: 0.8  # - ; operator 100 % -> this fraction of a valve sized up by 1/headroom (boomstab compare/tune size it, docs/tuning.md). Source: boomstab tune, both modes on one valve; boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    correction_limit: 1.0  # - ; max |correction| as valve fraction, both modes. Source: boomstab tune --mode fuzzy_pd (cost 17.27; reductions vs off on the same valve at 2/5/10/12 s: overshoot 11/33/10/16 %, settling 57/90/16/93 %)
    stale_timeout_s: 0.005  # s ; inputs older/newer than this fall back. Source: reasoning: 5 control periods of 1 ms (not searched)
