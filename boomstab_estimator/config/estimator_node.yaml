# Estimator parameters (seed Section 4, Eqs. 16-37). SI units; pressures *_abs_pa absolute.
# On a real rig every plant constant below comes from datasheets and identification on that
# rig. For the simulated rig the shipped numbers were identified against the plant's shipped
# parameter file boomstab_sim/config/plant_node.yaml ("calibration: plant_node.yaml" below);
# the estimator never imports the plant's code. The four normalisation ranges at the end are
# written by `boomstab ranges --out FILE` (see docs/estimator.md).
# Key /**/estimator_node: any namespace (rcl reads a bare estimator_node: as /estimator_node).
/**/estimator_node:
  ros__parameters:
    # --- cylinder geometry (seed Table 2, Eqs. 30-31)
    bore_diameter_m: 0.050            # m, D1 = 50 mm, seed Table 2 (A1 = 1.963e-3 m^2)
    rod_diameter_m: 0.025             # m, D2 = 25 mm, seed Table 2 (A2 = 1.473e-3 m^2)
    stroke_m: 0.325                   # m, 325 mm, seed Table 2
    piston_dead_volume_m3: 4.83935e-05     # m^3, V1min of Eq. 30 (calibration: plant_node.yaml)
    rod_dead_volume_m3: 5.87659e-05        # m^3, V2 at full stroke; V2max = this + A2*stroke (calibration: plant_node.yaml)
    line_volume_extend_m3: 0.000379364     # m^3, valve-to-CBV hose at P_we (calibration: plant_node.yaml work_port_volume_m3)
    line_volume_retract_m3: 0.000379364    # m^3, valve-to-CBV hose at P_wr (calibration: plant_node.yaml work_port_volume_m3)
    bulk_modulus_piston_pa: 1.25638e+09    # Pa, beta_1 effective (calibration: plant_node.yaml bulk_modulus_pa)
    bulk_modulus_rod_pa: 1.25638e+09       # Pa, beta_2 effective (calibration: plant_node.yaml bulk_modulus_pa)
    bulk_modulus_line_pa: 1.25638e+09      # Pa, hoses, effective (calibration: plant_node.yaml bulk_modulus_pa)
    atmospheric_pressure_abs_pa: 101325.0   # Pa abs, standard atmosphere
    chamber_pressure_floor_abs_pa: 2e4    # Pa abs, cavitation floor of the estimates (calibration: plant_node.yaml)
    # --- proportional valve (Eqs. 1-3, 16)
    valve_max_flow_m3s: 0.000167127        # m^3/s, Q_max = 10.0 l/min at 100 % (calibration: plant_node.yaml)
    spool_wn_rad_s: 574.21             # rad/s, omega_n of Eq. 3 (calibration: plant_node.yaml; datasheet on a rig)
    spool_zeta: 0.7                   # 1, zeta of Eq. 3 (calibration: plant_node.yaml)
    spool_full_stroke_time_s: 0.00484006  # s, slew limit 0 -> 100 % (calibration: plant_node.yaml)
    compensator_dp_pa: 10e5          # Pa, P_PC of Eq. 1, 10 bar (calibration: plant_node.yaml)
    meter_out_gain_ratio: 0.357583         # 1, meter-out / meter-in gain of the spool (calibration: plant_node.yaml)
    tank_pressure_abs_pa: 101325.0    # Pa abs, vented reservoir (reasoning)
    pump_flow_m3s: 4.5e-4             # m^3/s, 27 l/min fixed pump, seed Table 2
    relief_setting_pa: 150e5          # Pa gauge, main relief 150 bar, seed Table 2 (caps the compensator supply)
    relief_override_pa: 5e5         # Pa, relief fully open 5 bar above setting (calibration: plant_node.yaml)
    x_ideal_through_spool: true       # x_ideal (Eq. 35) follows the nominal spool, not the raw step (docs/estimator.md)
    operator_to_valve_gain: 1.0       # 1, valve fraction per operator fraction; set to the controller's headroom
    # --- one-way valves and lines (Eqs. 19-20, 22)
    r1_pa_s_m3: 2.97115e+08                 # Pa s/m^3, R1: one-way valve (Q/K)^2 linearised at Q_max, 0.50 bar (calibration: plant_node.yaml check_flow_gain)
    r_trans_extend_pa_s_m3: 2.1097e+09     # Pa s/m^3, R_trans(e): 3.5 bar at Q_max (calibration: plant_node.yaml line_resistance_extend_pa_s_m3)
    r2_pa_s_m3: 2.97115e+08                 # Pa s/m^3, R2, as R1 (calibration: plant_node.yaml check_flow_gain)
    r_trans_retract_pa_s_m3: 1.68853e+09    # Pa s/m^3, R_trans(r): 2.8 bar at Q_max (calibration: plant_node.yaml line_resistance_retract_pa_s_m3)
    # --- counterbalance valves for the return-side build-up (Eqs. 5-10, 14-15, 18)
    cbv_pilot_ratio: 3.0              # 1, alpha, seed Table 2
    cbv_flow_gain: 6.10248e-07             # m^3/s/sqrt(Pa), K_CBV fully open (calibration: plant_node.yaml)
    check_flow_gain: 7.5e-07           # m^3/s/sqrt(Pa), one-way valve fully open (calibration: plant_node.yaml)
    cbv_piston_crack_pa: 2.03585e+07       # Pa, 204 bar piston-side cracking (calibration: plant_node.yaml; <= P_max 280 bar, Table 2)
    cbv_piston_span_pa: 3.29485e+06         # Pa, 33 bar cracking-to-full-open (calibration: plant_node.yaml)
    cbv_rod_crack_pa: 2.594e+06           # Pa, 26 bar rod-side cracking (calibration: plant_node.yaml)
    cbv_rod_span_pa: 2.77668e+06            # Pa, 28 bar (calibration: plant_node.yaml)
    # --- stop modes (Eqs. 25-27)
    stop_after_retraction_piston_source: build_up    # Eq. 24 form: this rig's piston CBV closes after the stop ('work_port' = Eq. 26; docs/estimator.md)
    stop_after_retraction_rod_source: work_port      # Eq. 27: P2 = P_wr
    switch_blend_time_s: 0.02         # s, bumpless hand-over between pressure sources (reasoning: ~2 boom periods / pi)
    check_open_timeout_s: 0.1         # s, longest wait for the fed one-way valve to open at a motion start (reasoning: the hose fills in ~8 ms)
    # --- modes (Section 4.1)
    command_deadband: 0.01            # 1, |U_cmd| <= 1 % counts as zero (reasoning)
    valve_deadband: 0.01              # 1, spool open > 1 % (1.9e-6 m^3/s) moves the boom: no rest (reasoning)
    rest_settle_time_s: 1.0           # s, earliest rest after a stop; Table 6 settles within 0.73 s (seed)
    rest_steady_band_pa: 5.0e4        # Pa, 0.5 bar between fast and slow port low-passes (reasoning)
    rest_fast_filter_rad_s: 50.0      # rad/s, fast low-pass for the steadiness test (reasoning)
    rest_slow_filter_rad_s: 5.0       # rad/s, slow low-pass for the steadiness test (reasoning)
    # --- initial state (Section 4.2)
    initial_position_m: 0.010         # m, x_hat(0): parked position (calibration: plant_node.yaml initial_position_m; seed Section 4.2 uses 0 = fully retracted)
    initial_pressure_source: parameter        # P1(0) from the parameter below (a closed CBV hides it)
    initial_p_chamber_piston_abs_pa: 4.32642e+06   # Pa abs, holding pressure parked (calibration: plant_node.yaml, gravity_force_n / A1 + rod term)
    initial_p_chamber_rod_abs_pa: 3e5       # Pa abs, trapped rod-side pressure parked (calibration: plant_node.yaml initial_rod_pressure_abs_pa)
    # --- static load balance at a stop (addition to the seed, docs/estimator.md)
    load_average_time_s: 0.5          # s, average of the net pressure force while moving (reasoning: >> 60 ms boom period)
    static_correction_time_s: 0.3     # s, pull of a sealed chamber to the force balance; 0 = off (reasoning: ~5 boom periods)
    # --- inputs and their validity (issue 3)
    pressure_filter_rad_s: 0.0        # rad/s, low-pass on P_we, P_wr; 0 = none (docs/estimator.md)
    velocity_filter_rad_s: 500.0      # rad/s, low-pass on v_hat (reasoning: above the 85-140 rad/s boom mode)
    p_work_valid_min_abs_pa: 1325.0   # Pa abs, -1 bar gauge (issue 3)
    p_work_valid_max_abs_pa: 4.0101325e7   # Pa abs, 400 bar gauge (issue 3)
    degraded_after_samples: 10        # samples, 10 ms at 1 kHz of consecutive rejections (reasoning)
    # --- oscillation estimate (Section 4.3)
    highpass_cutoff_rad_s: 20.0       # rad/s, high-pass on x_error (feasibility notes 10-20 rad/s; docs/estimator.md)
    highpass_order: 2                 # 2nd-order Butterworth: removes ramps from flow-gain error (docs/estimator.md)
    derivative_cutoff_rad_s: 300.0    # rad/s, dx_error differentiator roll-off (docs/estimator.md)
    # The four ranges below: `boomstab ranges --out FILE` with its default grid (72 uncontrolled
    # runs: +-25/50/75/100 %, start at 0.1/0.5/0.9 stroke, mass_scale 0.5/1/1.5, margin 1.1)
    # on plant_node.yaml of commit 4d49479, 2026-12-13; rerun it when the plant is recalibrated.
    x_error_min_m: -0.002216          # m, min of x_error x 1.1 (boomstab ranges)
    x_error_max_m: 0.001897           # m, max of x_error x 1.1 (boomstab ranges)
    dx_error_min_m_s: -0.1113        # m/s, min of dx_error x 1.1 (boomstab ranges)
    dx_error_max_m_s: 0.1563         # m/s, max of dx_error x 1.1 (boomstab ranges)
