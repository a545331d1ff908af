# Parameters of the hydraulic boom plant (boomstab_sim.core.params.PlantParams).
# SI units throughout; *_abs_pa are absolute pressures, other pressures are settings
# (differences). "calibration in [a, b]" = fitted by `boomstab calibrate` (log-scaled
# bounds [a, b]) to the seed's Tables 5-6, no-control rows; docs/plant.md has the fit, its
# residuals and how it was reached. Long comments are kept on one line for the calibrator.
# Key /**/plant_node: any namespace (as rcl matches keys, a bare plant_node: is /plant_node only).
/**/plant_node:
  ros__parameters:
    # --- supply: pump, relief, tank (seed Figure 1 items 2-4, Table 2)
    pump_flow_m3s: 4.5e-4  # m^3/s, 27 l/min, seed Table 2
    relief_setting_pa: 150e5  # Pa gauge, main relief 150 bar, seed Table 2
    relief_override_pa: 5e5  # Pa, full pump flow 5 bar above cracking (reasoning)
    pump_line_volume_m3: 2.0e-4  # m^3, pump-to-valve hose and galleries (reasoning)
    atmospheric_pressure_abs_pa: 101325.0  # Pa absolute, standard atmosphere
    tank_pressure_abs_pa: 101325.0  # Pa absolute, vented reservoir (reasoning)
    # --- pressure-compensated proportional valve (Eqs. 1-3, 16)
    compensator_dp_pa: 10e5  # Pa, P_PC of Eq. 1 (typical 8-15 bar, reasoning)
    valve_max_flow_m3s: 0.000167127  # m^3/s at 100 % opening (10.0 l/min); calibration in [9, 12.3] l/min, kept below the 12.7 l/min that 325 mm in 3 s allows (feasibility notes)
    meter_out_gain_ratio: 0.357583  # meter-out (A->T, B->T) flow gain / meter-in gain; calibration in [0.2, 2] (a restrictive meter-out notch, common on valves for overrunning loads)
    spool_wn_rad_s: 574.21  # rad/s, Eq. 3 natural frequency; calibration within [150, 800] (hard constraint >= 150: valve with electrical position feedback)
    spool_zeta: 0.7  # Eq. 3 damping ratio (typical datasheet value)
    spool_full_stroke_time_s: 0.00484006  # s, slew limit 0->100 % for large steps; calibration in [3, 50] ms
    spool_rate_gain_1_s: 5000.0  # 1/s, small-signal gain of the slew limiter (reasoning)
    orifice_linear_dp_pa: 1e4  # Pa, below this an orifice turns laminar (regularisation)
    # --- lines, work ports, one-way valves (Eqs. 19-20)
    work_port_volume_m3: 0.000379364  # m^3, each work port: valve-to-counterbalance hose and galleries; calibration in [0.02, 0.5] l
    line_resistance_extend_pa_s_m3: 2.1097e+09  # Pa s/m^3, R1 + R_trans(e) of Eq. 20 (one-way valve + lines); calibration in [5e8, 5e10]
    line_resistance_retract_pa_s_m3: 1.68853e+09  # Pa s/m^3, R2 + R_trans(r) of Eq. 22; calibration in [5e8, 5e10]
    check_flow_gain: 7.5e-7  # m^3/s/sqrt(Pa), check valve fully open (2 bar at 20 l/min)
    # --- dual counterbalance valve (Eqs. 4-10, 14-15, Table 2)
    cbv_pilot_ratio: 3.0  # alpha, seed Table 2
    cbv_flow_gain: 6.10248e-07  # m^3/s/sqrt(Pa), K_CBV of Eqs. 9 and 14 at full opening; calibration in [5e-8, 1e-6]
    cbv_piston_crack_pa: 2.03585e+07  # Pa, P_cr of the piston-side CBV (Eq. 10); calibration in [100, 280] bar (Table 2: P_max 280 bar)
    cbv_piston_span_pa: 3.29485e+06  # Pa, P_OP - P_cr of the piston-side CBV; calibration in [0.5, 150] bar
    cbv_rod_crack_pa: 2.594e+06  # Pa, P_cr of the rod-side CBV (Eq. 15); calibration in [10, 80] bar
    cbv_rod_span_pa: 2.77668e+06  # Pa, P_OP - P_cr of the rod-side CBV; calibration in [0.5, 150] bar
    cbv_time_constant_s: 0.00504058  # s, counterbalance spool lag (pilot damping orifice); calibration in [1, 30] ms
    cbv_hysteresis_pa: 231579.0  # Pa, width of the pilot hysteresis band (spool friction); calibration in [0.5, 20] bar
    # --- cylinder (Table 2, Eqs. 11-13, 30-31)
    bore_diameter_m: 0.050  # m, D1, seed Table 2
    rod_diameter_m: 0.025  # m, D2, seed Table 2
    stroke_m: 0.325  # m, seed Table 2
    piston_dead_volume_m3: 4.83935e-05  # m^3, V1min of Eq. 30 incl. CBV block and short hose; calibration in [0.02, 0.5] l
    rod_dead_volume_m3: 5.87659e-05  # m^3, V2 at full extension (Eq. 31) incl. CBV block; calibration in [0.02, 0.5] l
    bulk_modulus_pa: 1.25638e+09  # Pa, effective bulk modulus incl. hose compliance; calibration in [0.5, 1.8] GPa
    cavitation_pressure_abs_pa: 2e4  # Pa abs, air-release floor (reasoning)
    cavitation_knee_pa: 5e4  # Pa, bulk modulus falls to 63 % this far above the floor
    cavitation_time_constant_s: 1e-3  # s, restoring time below the floor (regularisation)
    internal_leakage_m3_s_pa: 0.0  # m^3/(s Pa), Q_iL of Eq. 13, neglected (seed)
    # --- boom: equivalent inertia, gravity, friction, end stops (Eq. 11)
    mass_eff_kg: 1117.17  # kg, m_eff of Eq. 11 (boom and load, referred to the rod); calibration in [300, 3000]
    mass_position_slope: 0.0  # fraction of m_eff per stroke, m_eff(x) (reasoning)
    gravity_force_n: 8003.38  # N, F_L of Eq. 11, gravity load opposing extension (41 bar holding); calibration in [8, 20] kN, ends on its lower bound
    coulomb_friction_n: 34.1263  # N, Coulomb friction of Eq. 11 F_fr; calibration in [5, 300]
    static_friction_n: 80.0  # N, Stribeck peak, max(80 N, Coulomb) (reasoning: seals breakaway)
    stribeck_velocity_m_s: 5e-3  # m/s (reasoning)
    viscous_friction_n_s_m: 38.5288  # N s/m, viscous friction; calibration in [10, 2e4]
    friction_smoothing_velocity_m_s: 1e-3  # m/s, tanh regularisation of sign(v)
    end_stop_stiffness_n_m: 1e8  # N/m, steel stop (reasoning)
    end_stop_damping_n_s_m: 1e5  # N s/m (reasoning)
    # --- initial state
    initial_position_m: 0.010  # m, close to fully retracted (seed Section 4.2)
    initial_rod_pressure_abs_pa: 3e5  # Pa abs, trapped rod-side pressure (reasoning)
    # --- integrator
    integrator_substeps: 10  # ROS2 sub-steps per control period (convergence test)
    integrator_jacobian_interval: 5  # sub-steps between Jacobian updates (speed)
