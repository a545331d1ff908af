# Estimator parameters (seed Section 4, Eqs. 16-37). SI units; pressures *_abs_pa absolute.
# COMMISSIONED by `boomstab identify` on 2026-12-21 19:53 UTC, not copied from a plant model:
#   boomstab identify /tmp/plantfit/commissioning/bag --out boomstab_estimator/config/estimator_node.yaml --base /tmp/plantfit/commissioning/estimator_node.base.yaml
# bags: /tmp/plantfit/commissioning/bag (recorded by: boomstab sim --scenario boomstab_estimator/config/commissioning.yaml --noise-std-bar 0.625 --seed 1, on the shipped plant_node.yaml; base = the previously shipped estimator_node.yaml with datasheet values (scripts/datasheet_from_plant.py); script boomstab_estimator/scripts/commission_shipped.sh)
# base file (every value not listed as identified): /tmp/plantfit/commissioning/estimator_node.base.yaml
# fit: bounded least squares (trust-region reflective), output error of the estimator itself; 86 estimator runs, 125 s; The maximum number of function evaluations is exceeded.
# Identified (value, 95 % interval from the Jacobian, variance inflated by the largest AR(1) autocorrelation factor of the residual's channels; start value from the equation-error step or the base file):
#   valve_max_flow_m3s: 12.08 l/min [12.03 l/min, 12.14 l/min] (start 12.14 l/min)
#   r_trans_extend_pa_s_m3: 1.73e+09 Pa s/m^3 [1.194e+09 Pa s/m^3, 2.505e+09 Pa s/m^3] (start 7.818e+08 Pa s/m^3)
#   r_trans_retract_pa_s_m3: 1.211e+09 Pa s/m^3 [6.674e+08 Pa s/m^3, 2.198e+09 Pa s/m^3] (start 1.092e+09 Pa s/m^3)
#   bulk_modulus_rod_pa: 0.998 GPa [0.8679 GPa, 1.148 GPa] (start 1.048 GPa)
#   bulk_modulus_line_pa: 0.6616 GPa [0.547 GPa, 0.8001 GPa] (start 0.8755 GPa)
#   cbv_piston_crack_pa: 203.7 bar [199.8 bar, 207.7 bar] (start 190.3 bar)
#   cbv_pilot_time_constant_s: 1439 ms [1316 ms, 1573 ms] (start 1039 ms)
#   cbv_rod_pilot_time_constant_s: 915 ms [563 ms, 1487 ms] (start 789 ms)
#   spool_full_stroke_time_s: 11.93 ms [10.64 ms, 13.38 ms] (start 12.77 ms)
# Measured directly (mean +- std over the rest before the first motion):
#   initial_position_m: 0.01 +- 0 m
#   initial_p_chamber_piston_abs_pa: 3.31142e+06 +- 4.66e-10 Pa abs
#   initial_p_chamber_rod_abs_pa: 300000 +- 0 Pa abs
# Residuals per bag (start values -> identified): P1 RMSE, P2 RMSE, x RMSE, x final error; limit 5 % of the largest chamber pressure and 5 mm:
#   commissioning: P1 11.38 -> 4.71 bar, P2 0.65 -> 0.65 bar (limit 6.72 bar gauge), x 1.07 -> 0.43 mm, final 2.32 -> 1.00 mm
# Identifiability at the solution (sensitivity = RMS change of the normalised residual, 1 bar / 0.5 mm units, per +1 %; collinearity = |cos| to the span of the other fitted constants; interval as if fitted with them; identifiable = within a factor 1.2):
#   valve_max_flow_m3s: sensitivity 1.01, collinearity 0.634, 95 % within x/ 1: identifiable
#   r_trans_extend_pa_s_m3: sensitivity 0.0103, collinearity 0.219, 95 % within x/ 1.45: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.01 units)
#   r_trans_retract_pa_s_m3: sensitivity 0.00713, collinearity 0.489, 95 % within x/ 1.81: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.0071 units)
#   bulk_modulus_rod_pa: sensitivity 0.0934, collinearity 0.959, 95 % within x/ 1.15: identifiable
#   bulk_modulus_line_pa: sensitivity 0.0652, collinearity 0.954, 95 % within x/ 1.21: NOT identifiable: its effect is 0.954 collinear with the other fitted constants (only a combination is seen)
#   cbv_piston_crack_pa: sensitivity 0.455, collinearity 0.909, 95 % within x/ 1.02: identifiable
#   cbv_pilot_time_constant_s: sensitivity 0.0997, collinearity 0.909, 95 % within x/ 1.09: identifiable
#   cbv_rod_pilot_time_constant_s: sensitivity 0.00775, collinearity 0.168, 95 % within x/ 1.63: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.0077 units)
#   spool_full_stroke_time_s: sensitivity 0.0479, collinearity 0.735, 95 % within x/ 1.12: identifiable
#   bulk_modulus_piston_pa: sensitivity 0.0403, collinearity 0.615, 95 % within x/ 1.12: identifiable
#   cbv_rod_crack_pa: sensitivity 0.0141, collinearity 0.884, 95 % within x/ 1.76: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.014 units)
#   cbv_flow_gain: sensitivity 0.0243, collinearity 0.947, 95 % within x/ 1.61: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.024 units)
#   r1_pa_s_m3: sensitivity 0.00206, collinearity 0.986, 95 % within x/ 5.47e+04: NOT identifiable: its effect is 0.986 collinear with the other fitted constants (only a combination is seen)
#   r2_pa_s_m3: sensitivity 0.00175, collinearity 0.844, 95 % within x/ 51.8: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.0018 units)
#   piston_dead_volume_m3: sensitivity 0.0185, collinearity 0.650, 95 % within x/ 1.3: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.019 units)
#   rod_dead_volume_m3: sensitivity 0.062, collinearity 0.999, 95 % within x/ 3.64: NOT identifiable: its effect is 0.999 collinear with the other fitted constants (only a combination is seen)
#   line_volume_extend_m3: sensitivity 0.0591, collinearity 0.760, 95 % within x/ 1.1: identifiable
#   line_volume_retract_m3: sensitivity 0.0668, collinearity 0.997, 95 % within x/ 2.19: NOT identifiable: its effect is 0.997 collinear with the other fitted constants (only a combination is seen)
#   cbv_piston_span_pa: sensitivity 0.0276, collinearity 0.989, 95 % within x/ 2.51: NOT identifiable: its effect is 0.989 collinear with the other fitted constants (only a combination is seen)
#   cbv_rod_span_pa: sensitivity 0.00916, collinearity 0.988, 95 % within x/ 13.4: NOT identifiable: its effect is 0.988 collinear with the other fitted constants (only a combination is seen)
#   cbv_opening_exponent: sensitivity 0.0276, collinearity 0.982, 95 % within x/ 2.02: NOT identifiable: its effect is 0.982 collinear with the other fitted constants (only a combination is seen)
#   valve_centre_leakage_m3_s_pa: sensitivity 0.00341, collinearity 0.738, 95 % within x/ 5.02: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.0034 units)
#   check_flow_gain: sensitivity 0.000827, collinearity 0.204, 95 % within x/ 97.6: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.00083 units)
#   meter_out_gain_ratio: sensitivity 0.0341, collinearity 0.947, 95 % within x/ 1.4: NOT identifiable: too little effect on P1, P2, x (1 % moves them 0.034 units)
# The normalisation ranges (x_error_*, dx_error_*) are not identified here: `boomstab ranges --bags ... --into FILE` rewrites them.
# Key /**/estimator_node: any namespace (rcl reads a bare estimator_node: as /estimator_node).
/**/estimator_node:
  ros__parameters:
    # --- cylinder geometry (seed Table 2, Eqs. 30-31)
    bore_diameter_m: 0.050            # m, D1 = 50 mm, seed Table 2 (A1 = 1.963e-3 m^2)
    rod_diameter_m: 0.025             # m, D2 = 25 mm, seed Table 2 (A2 = 1.473e-3 m^2)
    stroke_m: 0.325                   # m, 325 mm, seed Table 2
    piston_dead_volume_m3: 0.000225618       # m^3, V1min of Eq. 30 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    rod_dead_volume_m3: 0.000499579          # m^3, V2 at full stroke (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    line_volume_extend_m3: 0.000346896       # m^3, valve-to-CBV hose at P_we (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml work_port_volume_m3)
    line_volume_retract_m3: 0.000346896      # m^3, valve-to-CBV hose at P_wr (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml work_port_volume_m3)
    bulk_modulus_piston_pa: 1.25638e+09    # Pa, beta_1 effective (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml bulk_modulus_pa)
    bulk_modulus_rod_pa: 9.98039e+08         # Pa, identified (boomstab identify): 95 % [8.679e+08, 1.148e+09], start 1.048e+09
    bulk_modulus_line_pa: 6.61554e+08        # Pa, identified (boomstab identify): 95 % [5.47e+08, 8.001e+08], start 8.755e+08
    atmospheric_pressure_abs_pa: 101325.0   # Pa abs, standard atmosphere
    chamber_pressure_floor_abs_pa: 2e4    # Pa abs, cavitation floor of the estimates (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    # --- proportional valve (Eqs. 1-3, 16)
    valve_max_flow_m3s: 0.000201414          # m^3/s, identified (boomstab identify): 95 % [0.0002005, 0.0002024], start 0.0002024
    spool_wn_rad_s: 174.15                   # rad/s, omega_n of Eq. 3 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    spool_zeta: 0.7                          # 1, zeta of Eq. 3 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    spool_full_stroke_time_s: 0.0119315      # s, identified (boomstab identify): 95 % [0.01064, 0.01338], start 0.01277
    compensator_dp_pa: 1e+06                 # Pa, P_PC of Eq. 1 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    meter_out_gain_ratio: 1.0                # 1, meter-out / meter-in gain of the spool (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    tank_pressure_abs_pa: 101325.0    # Pa abs, vented reservoir (reasoning)
    pump_flow_m3s: 4.5e-4             # m^3/s, 27 l/min fixed pump, seed Table 2
    relief_setting_pa: 1.5e+07               # Pa gauge, main relief 150 bar, seed Table 2 (caps the compensator supply)
    valve_centre_leakage_m3_s_pa: 4.3e-14    # m^3/(s Pa), spool centre leakage per port to tank (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    relief_override_pa: 5e5         # Pa, relief fully open 5 bar above setting (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    x_ideal_through_spool: true       # x_ideal (Eq. 35) follows the nominal spool, not the raw step (docs/estimator.md)
    operator_to_valve_gain: 1.0       # 1, valve fraction per operator fraction; set to the controller's headroom
    x_ideal_command_source: operator  # command x_ideal integrates: 'operator' or 'valve' (the valve command sent, the seed's U_cmd of Eqs. 35-36; docs/estimator.md)
    # --- one-way valves and lines (Eqs. 19-20, 22)
    r1_pa_s_m3: 3.61707e+08                  # Pa s/m^3, R1: one-way valve (Q/K)^2 linearised at Q_max (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml check_flow_gain)
    r_trans_extend_pa_s_m3: 1.72956e+09      # Pa s/m^3, identified (boomstab identify): 95 % [1.194e+09, 2.505e+09], start 7.818e+08
    r2_pa_s_m3: 3.61707e+08                  # Pa s/m^3, R2, as R1 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml check_flow_gain)
    r_trans_retract_pa_s_m3: 1.21127e+09     # Pa s/m^3, identified (boomstab identify): 95 % [6.674e+08, 2.198e+09], start 1.092e+09
    # --- counterbalance valves for the return-side build-up (Eqs. 5-10, 14-15, 18)
    cbv_pilot_ratio: 3.0              # 1, alpha, seed Table 2
    cbv_flow_gain: 3.18138e-07               # m^3/s/sqrt(Pa), K_CBV fully open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    check_flow_gain: 7.5e-07                 # m^3/s/sqrt(Pa), one-way valve fully open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_piston_crack_pa: 2.03693e+07         # Pa, identified (boomstab identify): 95 % [1.998e+07, 2.077e+07], start 1.903e+07
    cbv_piston_span_pa: 3.50996e+06          # Pa, cracking to full open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_rod_crack_pa: 3.63932e+06            # Pa, rod-side setting (start of the fit, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_rod_span_pa: 4.63049e+06             # Pa, cracking to full open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_opening_exponent: 1.30209            # 1, metering area ~ opening**n (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_pilot_time_constant_s: 1.43855       # s, identified (boomstab identify): 95 % [1.316, 1.573], start 1.039
    cbv_rod_pilot_time_constant_s: 0.914987  # s, identified (boomstab identify): 95 % [0.563, 1.487], start 0.789
    cbv_port_referenced: false               # vented cartridges: the seed's Eq. 5 in gauge pressures, port 2 does not enter (cartridge datasheet: not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    # --- stop modes (Eqs. 25-27)
    stop_after_extension_rod_source: valve_block # the centre leakage vents P_we after the stop, the rod-side CBV closes and holds P2 (Eq. 25 while it is open; docs/estimator.md)
    stop_after_retraction_piston_source: valve_block # P1 = P_we (Eq. 26) while the piston-side CBV is open, held once it closes
    stop_after_retraction_rod_source: valve_block # P2 = P_wr (Eq. 27) while its valve block is open, held once it closes
    check_open_margin_pa: 2e5          # Pa, port above a held chamber before its one-way valve counts as open (valve_block sources; reasoning: 3 sigma of a 0.25 %-of-250-bar transducer)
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
    initial_position_m: 0.01                 # m, measured at rest before the first motion (boomstab identify), std 0
    initial_pressure_source: parameter       # P1(0), P2(0) from the measured values above (closed CBVs hide them)
    initial_p_chamber_piston_abs_pa: 3.31142e+06 # Pa abs, measured at rest before the first motion (boomstab identify), std 4.66e-10
    initial_p_chamber_rod_abs_pa: 300000.0   # Pa abs, measured at rest before the first motion (boomstab identify), std 0
    # --- static load balance at a stop (addition to the seed, docs/estimator.md)
    load_average_time_s: 0.5          # s, average of the net pressure force while moving (reasoning: >> 60 ms boom period)
    static_correction_time_s: 0.3     # s, pull of a sealed chamber to the force balance; 0 = off (reasoning: ~5 boom periods)
    # --- end stops: x_hat re-referenced when the ports show the boom stalled on one (addition to the seed, docs/estimator.md)
    end_stop_recognition: true        # on an end stop the pump's flow crosses the relief, the fed port reads its setting, the return port tank
    end_stop_margin_pa: 10e5          # Pa, fed port >= 140 bar g (relief 150 bar - 10 bar) with the spool open that way (shipped plant: 155 bar g on the stops, at most 93 bar g extending; retracting, the rod port reaches the relief while the piston-side CBV opens, which the return-port test tells apart)
    end_stop_return_max_pa: 2.5e5     # Pa, return port <= 2.5 bar above tank: nothing flows out (4 sigma of the 0.625 bar transducer; shipped plant: 0.03 bar g on the stops, 17-22 bar g in steady motion)
    end_stop_confirm_time_s: 0.15     # s, both held this long (shipped plant: a retraction start shows them together for at most 61 ms at 3 bar)
    end_stop_window_m: 0.03           # m, largest |end - x_hat| re-referenced (reasoning: above the 25 mm the position drifts in 10 minutes off the stops, docs/estimator.md; a stall farther off is not taken for the stop)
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
    # The four ranges below are written by `boomstab ranges --into FILE` (provenance at the end).
    x_error_min_m: -0.00332797               # m, min of x_error x margin (boomstab ranges)
    x_error_max_m: 0.00566754                # m, max of x_error x margin (boomstab ranges)
    dx_error_min_m_s: -0.16631               # m/s, min of dx_error x margin (boomstab ranges)
    dx_error_max_m_s: 0.188939               # m/s, max of dx_error x margin (boomstab ranges)
# --- normalisation ranges: Written by `boomstab ranges` on 2026-12-21 19:53 UTC: 72 uncontrolled runs.
# --- normalisation ranges: levels +-0.25, 0.5, 0.75, 1; start positions 0.1, 0.5, 0.9 x stroke; mass scales 0.5, 1, 1.5 (last = maximum load); hold <= 2 s; margin 1.1.
# --- normalisation ranges: plant: shipped plant_node.yaml; estimator: boomstab_estimator/config/estimator_node.yaml.
