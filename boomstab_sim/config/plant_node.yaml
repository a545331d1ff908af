# Parameters of the hydraulic boom plant (boomstab_sim.core.params.PlantParams).
# SI units throughout; *_abs_pa are absolute pressures, other pressures are settings
# (differences). "calibration" = fitted by `boomstab calibrate` to the seed's Tables 5-6
# (no-control rows); see docs/plant.md for the fit and its residuals.
plant_node:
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
    valve_max_flow_m3s: 0.000171714  # m^3/s at 100 % opening, sized below the 12.7 l/min that 325 mm in 3 s allows (feasibility notes; calibration)
    meter_out_gain_ratio: 0.361508  # meter-out flow gain / meter-in flow gain (same spool)
    spool_wn_rad_s: 574.21  # rad/s, Eq. 3 natural frequency (calibration, >= 150)
    spool_zeta: 0.7  # Eq. 3 damping ratio (typical datasheet value)
    spool_full_stroke_time_s: 0.00527369  # s, slew limit 0->100 % (calibration)
    spool_rate_gain_1_s: 5000.0  # 1/s, small-signal gain of the slew limiter (reasoning)
    orifice_linear_dp_pa: 1e4  # Pa, below this an orifice turns laminar (regularisation)
    # --- lines, work ports, one-way valves (Eqs. 19-20)
    work_port_volume_m3: 0.000336924  # m^3, valve-to-counterbalance hose (reasoning)
    line_resistance_extend_pa_s_m3: 2.43404e+09  # Pa s/m^3, R1 + R_trans(e) of Eq. 20
    line_resistance_retract_pa_s_m3: 1.52963e+09  # Pa s/m^3, R2 + R_trans(r) of Eq. 22
    check_flow_gain: 7.5e-7  # m^3/s/sqrt(Pa), check valve fully open (2 bar at 20 l/min)
    # --- dual counterbalance valve (Eqs. 4-10, 14-15, Table 2)
    cbv_pilot_ratio: 3.0  # alpha, seed Table 2
    cbv_flow_gain: 5.90046e-07  # m^3/s/sqrt(Pa), fully open (10 bar at 20 l/min)
    cbv_piston_crack_pa: 2.07692e+07  # Pa, piston-side cracking (calibration; <= 280 bar)
    cbv_piston_span_pa: 3.20111e+06  # Pa, full-open minus cracking (calibration)
    cbv_rod_crack_pa: 2.75923e+06  # Pa, rod-side cracking (feasibility notes)
    cbv_rod_span_pa: 2.47215e+06  # Pa, full-open minus cracking (calibration)
    cbv_time_constant_s: 0.00548088  # s, counterbalance spool lag (calibration)
    cbv_hysteresis_pa: 209411  # Pa, width of the pilot hysteresis band (calibration)
    # --- cylinder (Table 2, Eqs. 11-13, 30-31)
    bore_diameter_m: 0.050  # m, D1, seed Table 2
    rod_diameter_m: 0.025  # m, D2, seed Table 2
    stroke_m: 0.325  # m, seed Table 2
    piston_dead_volume_m3: 5.23695e-05  # m^3, V1min of Eq. 30 incl. CBV block (reasoning)
    rod_dead_volume_m3: 5.71025e-05  # m^3, V2 at full extension, Eq. 31 (reasoning)
    bulk_modulus_pa: 1.21778e+09  # Pa, effective incl. hose compliance (calibration)
    cavitation_pressure_abs_pa: 2e4  # Pa abs, air-release floor (reasoning)
    cavitation_knee_pa: 5e4  # Pa, bulk modulus falls to 63 % this far above the floor
    cavitation_time_constant_s: 1e-3  # s, restoring time below the floor (regularisation)
    internal_leakage_m3_s_pa: 0.0  # m^3/(s Pa), Q_iL of Eq. 13, neglected (seed)
    # --- boom: equivalent inertia, gravity, friction, end stops (Eq. 11)
    mass_eff_kg: 1055.28  # kg, m_eff at mid-stroke (calibration)
    mass_position_slope: 0.0  # fraction of m_eff per stroke, m_eff(x) (reasoning)
    gravity_force_n: 8000.09  # N, F_L, load opposing extension (calibration)
    coulomb_friction_n: 33.0245  # N (feasibility notes)
    static_friction_n: 80  # N, Stribeck peak (reasoning)
    stribeck_velocity_m_s: 5e-3  # m/s (reasoning)
    viscous_friction_n_s_m: 39.0677  # N s/m (calibration)
    friction_smoothing_velocity_m_s: 1e-3  # m/s, tanh regularisation of sign(v)
    end_stop_stiffness_n_m: 1e8  # N/m, steel stop (reasoning)
    end_stop_damping_n_s_m: 1e5  # N s/m (reasoning)
    # --- initial state
    initial_position_m: 0.010  # m, close to fully retracted (seed Section 4.2)
    initial_rod_pressure_abs_pa: 3e5  # Pa abs, trapped rod-side pressure (reasoning)
    # --- integrator
    integrator_substeps: 10  # ROS2 sub-steps per control period (convergence test)
    integrator_jacobian_interval: 5  # sub-steps between Jacobian updates (speed)
