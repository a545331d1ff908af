# Estimator parameters (seed Section 4, Eqs. 16-37). SI units; pressures *_abs_pa absolute.
# COMMISSIONED by `boomstab identify` on 2026-12-16 23:10 UTC, not copied from a plant model:
#   boomstab identify out/commissioning/bag --out boomstab_estimator/config/estimator_node.yaml --base out/commissioning/estimator_node.base.yaml
# bags: out/commissioning/bag (recorded by: boomstab sim --scenario boomstab_estimator/config/commissioning.yaml --noise-std-bar 0.625 --seed 1, on the shipped plant_node.yaml (plant ca75199); base = the previously shipped estimator_node.yaml with datasheet values (scripts/datasheet_from_plant.py); identifiability table: docs/estimator.md (run on the first usable plant 4dea824))
# base file (every value not listed as identified): out/commissioning/estimator_node.base.yaml
# fit: bounded least squares (trust-region reflective), output error of the estimator itself; 40 estimator runs, 134 s; The maximum number of function evaluations is exceeded.
# Identified (value, 95 % interval from the Jacobian, variance inflated by the largest AR(1) autocorrelation factor of the residual's channels; start value from the equation-error step or the base file):
#   valve_max_flow_m3s: 8.219 l/min [8.026 l/min, 8.418 l/min] (start 8.062 l/min)
#   r_trans_extend_pa_s_m3: 2.79e+09 Pa s/m^3 [6.759e+08 Pa s/m^3, 1.152e+10 Pa s/m^3] (start 1.723e+09 Pa s/m^3)
#   r_trans_retract_pa_s_m3: 1.917e+09 Pa s/m^3 [2.283e+08 Pa s/m^3, 1.609e+10 Pa s/m^3] (start 1.157e+09 Pa s/m^3)
#   bulk_modulus_rod_pa: 1.048 GPa [0.8405 GPa, 1.306 GPa] (start 1.023 GPa)
#   bulk_modulus_line_pa: 0.8755 GPa [0.6336 GPa, 1.21 GPa] (start 0.891 GPa)
#   cbv_piston_crack_pa: 297.2 bar [288 bar, 306.7 bar] (start 300.3 bar)
#   cbv_pilot_time_constant_s: 496.2 ms [428.8 ms, 574.2 ms] (start 472.9 ms)
#   cbv_rod_pilot_time_constant_s: 132.5 ms [114 ms, 153.9 ms] (start 129.5 ms)
#   spool_full_stroke_time_s: 20.55 ms [18.03 ms, 23.42 ms] (start 20.49 ms)
# Measured directly (mean +- std over the rest before the first motion):
#   initial_position_m: 0.01 +- 0 m
#   initial_p_chamber_piston_abs_pa: 4.49566e+06 +- 0 Pa abs
#   initial_p_chamber_rod_abs_pa: 300000 +- 0 Pa abs
# Residuals per bag (start values -> identified): P1 RMSE, P2 RMSE, x RMSE, x final error; limit 5 % of the largest chamber pressure and 5 mm:
#   commissioning: P1 6.67 -> 6.35 bar, P2 3.31 -> 3.36 bar (limit 8.24 bar gauge), x 1.35 -> 0.51 mm, final 0.63 -> 0.26 mm
# The normalisation ranges (x_error_*, dx_error_*) are not identified here: `boomstab ranges --bags ... --into FILE` rewrites them.
# Key /**/estimator_node: any namespace (rcl reads a bare estimator_node: as /estimator_node).
/**/estimator_node:
  ros__parameters:
    # --- cylinder geometry (seed Table 2, Eqs. 30-31)
    bore_diameter_m: 0.050            # m, D1 = 50 mm, seed Table 2 (A1 = 1.963e-3 m^2)
    rod_diameter_m: 0.025             # m, D2 = 25 mm, seed Table 2 (A2 = 1.473e-3 m^2)
    stroke_m: 0.325                   # m, 325 mm, seed Table 2
    piston_dead_volume_m3: 9.11149e-05       # m^3, V1min of Eq. 30 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    rod_dead_volume_m3: 0.000188441          # m^3, V2 at full stroke (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    line_volume_extend_m3: 0.000226519       # m^3, valve-to-CBV hose at P_we (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml work_port_volume_m3)
    line_volume_retract_m3: 0.000226519      # m^3, valve-to-CBV hose at P_wr (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml work_port_volume_m3)
    bulk_modulus_piston_pa: 1.25638e+09    # Pa, beta_1 effective (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml bulk_modulus_pa)
    bulk_modulus_rod_pa: 1.04776e+09         # Pa, identified (boomstab identify): 95 % [8.405e+08, 1.306e+09], start 1.023e+09
    bulk_modulus_line_pa: 8.75493e+08        # Pa, identified (boomstab identify): 95 % [6.336e+08, 1.21e+09], start 8.91e+08
    atmospheric_pressure_abs_pa: 101325.0   # Pa abs, standard atmosphere
    chamber_pressure_floor_abs_pa: 2e4    # Pa abs, cavitation floor of the estimates (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    # --- proportional valve (Eqs. 1-3, 16)
    valve_max_flow_m3s: 0.000136989          # m^3/s, identified (boomstab identify): 95 % [0.0001338, 0.0001403], start 0.0001344
    spool_wn_rad_s: 271.469                  # rad/s, omega_n of Eq. 3 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    spool_zeta: 0.7                          # 1, zeta of Eq. 3 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    spool_full_stroke_time_s: 0.0205505      # s, identified (boomstab identify): 95 % [0.01803, 0.02342], start 0.02049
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
    r1_pa_s_m3: 2.48309e+08                  # Pa s/m^3, R1: one-way valve (Q/K)^2 linearised at Q_max (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml check_flow_gain)
    r_trans_extend_pa_s_m3: 2.79039e+09      # Pa s/m^3, identified (boomstab identify): 95 % [6.759e+08, 1.152e+10], start 1.723e+09
    r2_pa_s_m3: 2.48309e+08                  # Pa s/m^3, R2, as R1 (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml check_flow_gain)
    r_trans_retract_pa_s_m3: 1.91676e+09     # Pa s/m^3, identified (boomstab identify): 95 % [2.283e+08, 1.609e+10], start 1.157e+09
    # --- counterbalance valves for the return-side build-up (Eqs. 5-10, 14-15, 18)
    cbv_pilot_ratio: 3.0              # 1, alpha, seed Table 2
    cbv_flow_gain: 1.32362e-06               # m^3/s/sqrt(Pa), K_CBV fully open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    check_flow_gain: 7.5e-07                 # m^3/s/sqrt(Pa), one-way valve fully open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_piston_crack_pa: 2.9719e+07          # Pa, identified (boomstab identify): 95 % [2.88e+07, 3.067e+07], start 3.003e+07
    cbv_piston_span_pa: 1.3736e+06           # Pa, cracking to full open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_rod_crack_pa: 3.94731e+06            # Pa, rod-side setting (start of the fit, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_rod_span_pa: 6.03705e+06             # Pa, cracking to full open (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_opening_exponent: 1.0925             # 1, metering area ~ opening**n (not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml)
    cbv_pilot_time_constant_s: 0.496207      # s, identified (boomstab identify): 95 % [0.4288, 0.5742], start 0.4729
    cbv_rod_pilot_time_constant_s: 0.132457  # s, identified (boomstab identify): 95 % [0.114, 0.1539], start 0.1295
    cbv_port_referenced: true                # the valve-side port on the poppet back adds (1 + alpha) x its pressure to the setting (cartridge datasheet)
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
    initial_p_chamber_piston_abs_pa: 4.49566e+06 # Pa abs, measured at rest before the first motion (boomstab identify), std 0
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
    x_error_min_m: -0.00225213               # m, min of x_error x margin (boomstab ranges)
    x_error_max_m: 0.00264662                # m, max of x_error x margin (boomstab ranges)
    dx_error_min_m_s: -0.0730698             # m/s, min of dx_error x margin (boomstab ranges)
    dx_error_max_m_s: 0.159688               # m/s, max of dx_error x margin (boomstab ranges)
# --- normalisation ranges: Written by `boomstab ranges` on 2026-12-16 23:11 UTC: 72 uncontrolled runs.
# --- normalisation ranges: levels +-0.25, 0.5, 0.75, 1; start positions 0.1, 0.5, 0.9 x stroke; mass scales 0.5, 1, 1.5 (last = maximum load); hold <= 2 s; margin 1.1.
# --- normalisation ranges: plant: shipped plant_node.yaml; estimator: boomstab_estimator/config/estimator_node.yaml.
