# Ranges of the plant variations `boomstab sweep` draws (boomstab_lab.sweep_ranges).
# Plain YAML, like the scenario files: every variant is the scenario's machine (plant_node.yaml
# with the scenario's own plant_scales and overrides) with these factors applied through the
# scenario's `mass_scale`, `plant_scales` and `noise` keys, so each variant is one machine
# validated by PlantParams / NoiseParams / Scenario: a factor that leaves a parameter's valid
# range is an error (checked for each range's ends when this file is loaded, and for every
# sample), never clipped.
# Each entry: min, max, and optionally distribution: uniform (default) or log_uniform (min > 0).
# Values: mass_scale and plant_scales are factors (-); noise entries are absolute (SI units).
# Sample i's values come from numpy SeedSequence(seed).spawn()[i] alone, drawn in the sorted
# order of the entry names (mass_scale, noise.*, plant_scales.*).

# Inertia and gravity load together, as the scenarios' mass_scale (a payload on the boom:
# m_eff and F_L both scale). 0.5-1.5: issue 13; the evaluation suite's eval_mass_0p5 /
# eval_mass_1p5 (docs/tuning.md). At 1.5 the holding pressure is 64 bar, below the piston-side
# CBV setting / 1.3 (208 bar), so the CBV still holds the load.
mass_scale: {min: 0.5, max: 1.5}

plant_scales:
  # Effective bulk modulus (oil with entrained air, temperature, hose compliance): x0.85 to
  # x1.15 of the calibrated 1.05 GPa, the evaluation suite's spread (eval_bulk_0p85 /
  # eval_bulk_1p15); 0.90-1.21 GPa stays inside the calibration bounds [0.8, 1.8] GPa.
  bulk_modulus:
    fields: [bulk_modulus_pa]
    min: 0.85
    max: 1.15
  # Piston-side CBV setting (190.3 bar): a hand-adjusted cartridge's set point, +-10 % (the
  # evaluation suite's eval_cbv_0p9 / eval_cbv_1p1); 1.1 x 190.3 = 209 bar, inside the Sun
  # CBCA's 280 bar maximum setting (seed Table 2), above which PlantParams rejects a factor.
  cbv_piston_setting:
    fields: [cbv_piston_crack_pa]
    min: 0.9
    max: 1.1
  # Rod-side CBV setting (36.4 bar): +-10 % set-point spread (eval_cbv_0p9 / eval_cbv_1p1);
  # at x0.9 the reseat band 2 x 1.66 bar is 10.1 % of the setting (limit 15 %, Sun).
  cbv_rod_setting:
    fields: [cbv_rod_crack_pa]
    min: 0.9
    max: 1.1
  # Cylinder seal friction (Coulomb, breakaway and viscous together, so breakaway >= Coulomb
  # holds): x0.5 to x2 (seal wear, temperature; eval_friction_0p5 / eval_friction_2),
  # log-uniform so that halving and doubling are equally likely.
  friction:
    fields: [coulomb_friction_n, static_friction_n, viscous_friction_n_s_m]
    min: 0.5
    max: 2.0
    distribution: log_uniform

noise:
  # Work-port pressure transducers: from ideal (0) to the transducer model of docs/tuning.md,
  # a 0-250 bar thin-film transducer, accuracy 0.25 % FS = 0.625 bar taken whole as random
  # per-sample noise (conservative). Pa, standard deviation per 1 ms sample.
  pressure_std_pa: {min: 0.0, max: 62500.0}
  # First-order transducer lag: none to 0.5 ms (response time <= 1 ms, 10-90 %, of the class).
  filter_time_constant_s: {min: 0.0, max: 0.0005}
