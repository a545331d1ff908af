# Parameters of boomstab_controller's controller_node (ControllerParams in core/params.py).
# Gains act on the estimator's physical high-passed x_error (m) and dx_error (m/s): kp in 1/m,
# kd in s/m. The gains are `boomstab tune`'s on the training suite; how they were found, their
# costs and their results: docs/tuning.md. Key /**/controller_node: any namespace (rcl reads a
# bare key as the root one).
/**/controller_node:
  ros__parameters:
    mode: fuzzy_pd  # - ; off | pd | fuzzy_pd | pressure_feedback. Source: seed Section 5
    kp_min: -43.75  # 1/m ; Kp at K'p = 0. Source: boomstab tune (docs/tuning.md)
    kp_max: -125.0  # 1/m ; Kp at K'p = 1. Source: boomstab tune (docs/tuning.md)
    kd_min: 0.0  # s/m ; Kd at K'd = 0. Source: boomstab tune (docs/tuning.md)
    kd_max: -1.0  # s/m ; Kd at K'd = 1. Source: boomstab tune (docs/tuning.md)
    kp_fixed: -100.0  # 1/m ; mode pd. Source: boomstab tune (docs/tuning.md)
    kd_fixed: 0.0  # s/m ; mode pd. Source: boomstab tune (docs/tuning.md)
    command_headroom: 1.0  # - ; operator 100 % -> this fraction of the plant file's valve, every mode. Source: not searched (docs/tuning.md section 1)
    correction_limit: 1.0  # - ; max |correction| as valve fraction, every mode. Source: not searched (1: only the valve's range limits it)
    stale_timeout_s: 0.005  # s ; inputs older or newer than this fall back. Source: 5 control periods of 1 ms (not searched)
    x_error_norm_scale: 1.0  # - ; scheduler input x_error_norm x this, clipped. Source: boomstab tune (docs/tuning.md)
    dx_error_norm_scale: 1.0  # - ; scheduler input dx_error_norm x this, clipped. Source: boomstab tune (docs/tuning.md)
    pressure_feedback_gain: -3e-07  # 1/Pa ; mode pressure_feedback, valve fraction per Pa of high-passed load pressure. Source: boomstab tune (docs/tuning.md)
    pressure_feedback_corner_rad_s: 70.0  # rad/s ; its high-pass corner. Source: boomstab tune (docs/tuning.md)
    load_pressure_area_ratio: 0.75  # - ; A2/A1. Source: seed Table 2, bore 50 mm, rod 25 mm: (50^2 - 25^2) / 50^2
    correction_lowpass_rad_s: 300.0  # rad/s ; first-order low-pass on the correction, every mode (0 = none). Source: not searched (docs/tuning.md section 1)
    gate_enabled: true  # - ; gate the correction by the estimator's mode and x_error (core/gate.py), every controlled mode. Source: docs/controller.md (The gate)
    gate_extend_delay_s: 0.0  # s ; gate shut this long into an extension. Source: reasoning, lifting opens no counterbalance valve first (docs/controller.md)
    gate_retract_delay_s: 0.2  # s ; gate shut this long into a retraction. Source: the piston-side CBV cracks 0.19 s into the paper's lowering (docs/controller.md)
    gate_fade_s: 0.01  # s ; the gate's gain 0 -> 1 or back (bumpless). Source: paper-case probes (docs/controller.md)
    gate_ring_threshold_m: 0.0002  # m ; in a stop the gate shuts once the |x_error| envelope is below this. Source: measured ring envelopes (docs/controller.md)
    gate_stop_max_s: 0.15  # s ; in a stop the gate shuts at the latest this long after it. Source: paper-case probes of the pressure ratchet (docs/controller.md)
    gate_envelope_time_s: 0.05  # s ; decay time of the |x_error| envelope's peak hold. Source: holds a peak across a half period (31 ms) of the boom mode
