# Parameters of the hydraulic boom plant (boomstab_sim.core.params.PlantParams).
# SI units throughout; *_abs_pa are absolute pressures, other pressures are settings
# (differences). "calibration in [a, b]" = fitted by `boomstab calibrate` (log-scaled
# bounds [a, b]) to the seed's Tables 5-6, no-control rows; docs/plant.md has the fit, its
# residuals and how it was reached. Long comments are kept on one line for the calibrator.
# This file is the machine: the calibration ran with the valve command equal to the operator
# command (no command headroom, no run-time valve resizing), so `ros2 run`, the bringup,
# `boomstab sim` and `compare` all run the machine defined here.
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
    valve_max_flow_m3s: 0.00020346  # m^3/s at 100 % opening with the compensator holding P_PC across the P->A (P->B) edge; calibration in [6, 12.3] l/min (a 4WREE 6 comes in rated flows of 4-32 l/min at 10 bar, Bosch Rexroth RE 29105; below the 12.7 l/min that 325 mm in 3 s allows)
    meter_out_gain_ratio: 1.0  # A->T meter-out (the lowering path) flow gain / meter-in gain: full-size notch, so the main valve does not throttle the lowering (Rexroth 4WREE spools E and E1-: A->T qV max)
    meter_out_rod_gain_ratio: 0.5  # B->T meter-out (the extension path) flow gain / meter-in gain: a B->T notch of half the P->A area, as on the Rexroth 4WREE E1- spool for differential cylinders (B->T qV/2); the P->B and A->T edges here are full size
    valve_centre_leakage_m3_s_pa: 4.3e-14  # m^3/(s Pa), each work port to tank, spool centred: 0.00026 l/(min bar) (Festo FluidSIM proportional valve with position controller, art-systems.de), 26 cm^3/min at 100 bar
    spool_wn_rad_s: 174.15  # rad/s, Eq. 3 small-signal natural frequency of the spool with its position loop; calibration in [150, 450] (>= 150 enforced: proportional valve with electrical position feedback, e.g. Bosch Rexroth 4WREE 6, RE 29105)
    spool_zeta: 0.7  # Eq. 3 damping ratio (typical datasheet value)
    spool_full_stroke_time_s: 0.0127684  # s, slew limit 0->100 % for large steps; calibration in [12, 45] ms (a position-controlled proportional valve takes some tens of ms for a full step; Festo FluidSIM states < 12 ms 0-100 % for its fastest, art-systems.de)
    spool_rate_gain_1_s: 5000.0  # 1/s, small-signal gain of the slew limiter (reasoning)
    orifice_linear_dp_pa: 1e4  # Pa, below this an orifice turns laminar (regularisation)
    # --- lines, work ports, one-way valves (Eqs. 19-20)
    work_port_volume_m3: 0.000346896  # m^3, each work port: valve-to-counterbalance hose and galleries; calibration in [0.02, 0.5] l
    line_resistance_extend_pa_s_m3: 8.243e+08  # Pa s/m^3, R1 + R_trans(e) of Eq. 20 (one-way valve + lines); calibration in [5e8, 6e9] (at most 10 bar at 10 l/min)
    line_resistance_retract_pa_s_m3: 1.13617e+09  # Pa s/m^3, R2 + R_trans(r) of Eq. 22; calibration in [5e8, 6e9]
    check_flow_gain: 7.5e-7  # m^3/s/sqrt(Pa), check valve fully open (2 bar at 20 l/min)
    # --- dual counterbalance valve (Eqs. 4-10, 14-15, Table 2): two vented 3:1 cartridges (spring chamber to atmosphere, so port-2 back pressure does not enter the force balance: Sun 4-port vented counterbalance CWCA, the vented construction as on sunhydraulics.com/model/MWDP) of the size of the Sun CBCA (15 gpm, 3:1, 70-280 bar "H" or 28-105 bar "I" adjustment range, sunhydraulics.com/model/CBCA)
    cbv_pilot_ratio: 3.0  # alpha, seed Table 2 (Sun CBCA: 3:1)
    cbv_flow_gain: 3.18138e-07  # m^3/s/sqrt(Pa), K_CBV of Eq. 9 at full stroke (the fit: 19 l/min at 10 bar, so the cartridge's rated 15 gpm = 57 l/min passes at 89.2 bar); calibration in [3e-7, 2e-6]
    cbv_opening_exponent: 1.30209  # metering area ~ stroke**n, progressive from cracking; calibration in [1, 3]
    cbv_piston_crack_pa: 1.90329e+07  # Pa, P_cr of Eq. 10, the setting (P1 + 3 P_pilot, gauge, at cracking: Eq. 5); calibration in [70, 280] bar (Sun "H" range, Table 2 P_max 280 bar) and >= 1.3 x the holding pressure (Sun: set at least 1.3 x the maximum load-induced pressure)
    cbv_piston_span_pa: 3.50996e+06  # Pa, P_OP - P_cr: opening pressure from cracking to full stroke; calibration in [10, 150] bar
    cbv_rod_crack_pa: 3.63932e+06  # Pa, rod-side setting (P2 + 3 P_pilot, gauge, at cracking: Eq. 15): the same 3:1 cartridge; calibration in [28, 280] bar (Sun "I" 28-105 bar or "H" 70-280 bar range)
    cbv_rod_span_pa: 4.63049e+06  # Pa; calibration in [10, 150] bar
    cbv_poppet_wn_rad_s: 1131.49  # rad/s, sqrt(spring rate / poppet and pilot-piston mass); calibration in [600, 3000]
    cbv_poppet_zeta: 2.45674  # damping ratio of the poppet with its pilot piston, which displaces pilot oil through the damping capillary (that dashpot alone would give several hundred); calibration in [0.05, 10]
    cbv_flow_force_coefficient: 0.59918  # closing flow force / (dp x seat area) at full stroke (2 Cd cos(69 deg) A_open/a <= 0.6); calibration in [0.01, 0.6]
    cbv_friction_pa: 165535.0  # Pa, poppet seal friction over the seat area; the reseat band is twice it (validated <= 15 % of the setting: Sun "reseat exceeds 85 % of set pressure"); calibration in [0.2, 2] bar
    cbv_friction_rate_1_s: 100.0  # 1/s, tanh regularisation of the friction sign: full friction above a full stroke in 10 ms (regularisation; a sharper sign makes the 0.1 ms ROS2 sub-step cycle)
    cbv_seat_diameter_m: 6.0e-3  # m, poppet seat of a T-11A-cavity cartridge (reasoning)
    cbv_poppet_stroke_m: 1.5e-3  # m, poppet stroke to full open (reasoning)
    cbv_pilot_volume_m3: 5e-7  # m^3, oil in the pilot-piston chamber (reasoning)
    cbv_pilot_orifice_diameter_m: 0.000150582  # m, bore of the pilot damping capillary (laminar, Hagen-Poiseuille G = pi d^4 / (128 mu L)); calibration in [0.15, 0.8] mm
    cbv_pilot_orifice_length_m: 3e-3  # m, length of the pilot damping capillary (reasoning: a damping plug)
    cbv_pilot_leakage_m3_s_pa: 7.6e-14  # m^3/(s Pa), pilot section port 3 -> port 2 (Sun CBCA: up to 2 in^3/min at 1000 psi = 32 cm^3/min at 70 bar)
    oil_viscosity_pa_s: 0.040  # Pa s, ISO VG 46 mineral oil at 40 C (46 mm^2/s x 870 kg/m^3)
    # --- cylinder (Table 2, Eqs. 11-13, 30-31)
    bore_diameter_m: 0.050  # m, D1, seed Table 2
    rod_diameter_m: 0.025  # m, D2, seed Table 2
    stroke_m: 0.325  # m, seed Table 2
    piston_dead_volume_m3: 0.000225618  # m^3, V1min of Eq. 30 incl. CBV block and short hose; calibration in [0.02, 0.5] l
    rod_dead_volume_m3: 0.000499579  # m^3, V2 at full extension (Eq. 31) incl. CBV block; calibration in [0.02, 0.5] l
    bulk_modulus_pa: 9.30621e+08  # Pa, effective bulk modulus incl. hose compliance; calibration in [0.8, 1.8] GPa
    cavitation_pressure_abs_pa: 3e4  # Pa abs, gas release: the bulk modulus is halved there and falls exponentially below it (conservative: no oil is created)
    cavitation_knee_pa: 3e3  # Pa, width of the gas-release transition (the bulk modulus is 1e-4 of itself 0.28 bar below p_cav, so no pressure reaches 0 abs)
    internal_leakage_m3_s_pa: 0.0  # m^3/(s Pa), Q_iL of Eq. 13, neglected (seed)
    # --- boom: equivalent inertia, gravity, friction, end stops (Eq. 11)
    mass_eff_kg: 634.117  # kg, m_eff of Eq. 11 referred to the rod: a 592 kg mass on a 0.26 m arm lifted through a 0.25 m lever, m_eff = M (R/r)^2 (docs/plant.md); calibration in [500, 2000]
    mass_position_slope: 0.0  # fraction of m_eff per stroke, m_eff(x) (reasoning)
    gravity_force_n: 6010.44  # N, F_L of Eq. 11, gravity load opposing extension: the same arm horizontal, M g R / r (30.6 bar holding); calibration in [6, 20] kN
    coulomb_friction_n: 158.759  # N, Coulomb friction of Eq. 11 F_fr, piston and rod seals of a 50/25 mm cylinder (a few hundred N); calibration in [150, 380]
    static_friction_n: 350.0  # N, Stribeck (breakaway) peak, about 1.3 x Coulomb (reasoning: seal breakaway; kept >= Coulomb)
    stribeck_velocity_m_s: 5e-3  # m/s (reasoning)
    viscous_friction_n_s_m: 1249.89  # N s/m, viscous friction of the seals; calibration in [100, 5000]
    friction_smoothing_velocity_m_s: 1e-3  # m/s, tanh regularisation of sign(v)
    end_stop_stiffness_n_m: 1e8  # N/m, steel stop (reasoning)
    end_stop_damping_n_s_m: 1e5  # N s/m (reasoning)
    # --- initial state
    initial_position_m: 0.010  # m, close to fully retracted (seed Section 4.2)
    initial_rod_pressure_abs_pa: 3e5  # Pa abs, trapped rod-side pressure (reasoning)
    # --- integrator
    integrator_substeps: 10  # ROS2 sub-steps per control period (convergence test)
    integrator_jacobian_interval: 5  # sub-steps between Jacobian updates (speed)
