# Paper 001: three-axis (z, theta_x, theta_y) tripod platform with APA 120ML actuators
# (stage id tripod_3axis). ROS 2 params-file format; namespace /tripod_3axis. SI units.
# Sources and reasoning for every value: docs/tripod_3axis.md.
# [R] read in the paper, [S] our choice (stated why in the docs), [C] calibrated to a paper
# number, [D] derived.

stage_sim:
  ros__parameters:
    seed: 1                          # ChaCha8 seed of all sensor noise; same seed -> bit-identical
    physics_substeps: 2              # [S] physics steps per 100 us control period
    # [C] modal damping of the open-circuit mechanical model (17): 0, because Table 1's real
    # parts (-7, -8, -9 1/s) are the amplifier-resistance (R_e) shunt damping alone.
    mechanical_damping_ratio: 0.0
    flexure5_coupling_nm_per_rad: 0.0  # [S] k_5,xy of flexure 5 (not in Table 2)
    hysteresis: true                 # simulate the APA hysteresis (variation of C')
    accelerometer:                   # the three accelerometers at a, b, c
      noise_rms_m_per_s2: 2.0e-3     # [S] ~0.2 mg broadband, a 100 mV/g IEPE sensor
      highpass_hz: 0.5               # [S] IEPE coupling
      range_m_per_s2: 490.0          # [S] +-50 g
      adc_bits: 24                   # [S] DS1103 channel with a 24-bit front end
    # node set (flexstage launch tripod_3axis; nodes/src/tripod):
    rate_hz: 1000.0                  # [S] sensor publication rate; the physics substeps inside
    publish_clock: false             # publish /clock with the simulated time
    real_time_factor: 1.0            # simulated seconds per wall second

apa_driver:
  ros__parameters:
    # Cedrat APA 120ML behind its amplifier (docs/tripod_3axis.md, "APA 120ML").
    apa:
      stiffness_n_per_m: 2.0e6         # [S] k_p at constant charge, catalogue order (unverified)
      charge_gain_m_per_c: 0.25016     # [C] alpha_pzt: Table 1 z root (1227 rad/s) + 120 um stroke
      capacitance_f: 2.2978e-6         # [C] small-signal C (same two constraints)
      resistance_ohm: 41.34            # [C] R_e: Table 1 electrical roots (mean -12696 1/s)
      voltage_min_v: -20.0             # [R/S] Cedrat APA range
      voltage_max_v: 150.0             # [R/S]
      hysteresis_fraction: 0.12        # [S] major displacement-voltage loop width, 10-15 % for PZT
      hysteresis_operators: 20         # [S] Prandtl-Ishlinskii play operators
      sg_noise_rms_m: 1.5e-9           # [S] strain-gauge noise per sample (16-bit conditioner)
    # node set: the driver's loop and watchdog (safe state: hold, then ramp to 0 V)
    rate_hz: 1000.0
    watchdog_periods: 20             # [S] 20 ms without a command -> safe state
    hold_s: 0.5                      # [S] last voltage held
    ramp_s: 2.0                      # [S] then ramped to 0 V

sensor_fusion:
  ros__parameters:
    observer_bandwidth_hz: 100.0     # [S] strain gauge below, accelerometers above
    rate_hz: 1000.0                  # node set loop rate

controller:
  ros__parameters:
    sample_time_s: 1.0e-4            # [S] DS1103 loop at 10 kHz ("dt much shorter than the response")
    k_fl_per_s: [200.0, 200.0, 200.0]  # [R] Table 1: error roots at -200 1/s
    hysteresis_compensation: true    # [R] Eqs. 36-40
    # [S] low-pass on the compensation voltage: the unfiltered compensator cancels the R_e
    # shunt damping (the model's only damping) and rings; 150 Hz keeps zeta ~0.005.
    compensator_filter_hz: 150.0
    reference_smoother_hz: 50.0      # [S] C3 smoother for sampled setpoints
    reference_max_frequency_hz: 50.0 # [S] band a sampled setpoint may use to count as C3
    non_c3_policy: smooth            # reject | smooth (smoothed with a warning)
    # node set: 1 kHz loop; K_fl lower than Table 1's 200 because the DDS chain delays the
    # feedback by 5-20 ms on a shared machine (loop K_fl e^-st/s: 61 deg margin at 25 1/s, 20 ms;
    # 50 1/s left 33 deg and failed the peer settle checks in about half of the runs)
    rate_hz: 1000.0
    node_k_fl_per_s: [25.0, 25.0, 25.0]
    stale_periods: 20                # no state estimate for 20 ms -> hold
    workspace_min: [-10.0e-6, -1.0e-3, -1.0e-3]   # [S] accepted set-points z, theta_x, theta_y
    workspace_max: [80.0e-6, 1.0e-3, 1.0e-3]      # [S] (APA range -20..150 V about rest)
    # node set, limits (docs/limits.md): the hard limits above and these may not be weakened live
    stroke_margin_m: 2.0e-6          # [S] APA headroom at both stroke ends for a reachable set-point
    assumed_delay_periods: 10        # [S] node-chain delay the K_fl check assumes (10 ms)
    min_gain_margin: 1.2             # [S] gain margin live K_fl must keep in the loop model
    slew_rate: [2.0e-3, 20.0e-3, 20.0e-3]        # [S] reference slew z, theta_x, theta_y
    on_target_window: [0.2e-6, 5.0e-6, 5.0e-6]  # [S] on target within this
    settle_time_s: 0.02              # [S] ... for this long
    divergence_error: [20.0e-6, 0.3e-3, 0.3e-3]  # [S] tracking error that counts as diverging
    divergence_periods: 100          # [S] ... for 100 ms: trip to rest (0 V)
    saturation_error: [2.0e-6, 30.0e-6, 30.0e-6]  # [S] error that counts while an APA is clamped (the stroke margin covers model error)
    saturation_periods: 200          # [S] ... clamped for 200 ms: trip to rest (following error)

kinematics:
  ros__parameters:
    rate_hz: 1000.0                  # node set: flat command -> APA voltages (Eq. 30)

experiments:
  ros__parameters:
    pyramid_peaks: [25.0e-6, 100.0e-6, -100.0e-6]  # [S] z 25 um (Figs. 12/13 axes), rotations 100 urad
    pyramid_steps_up: 5              # [S] 5 um steps in z
    pyramid_duration_s: 50.0         # [R] Figs. 12/13 time axis
    pyramid_lambda_per_s: 10.0       # [S] Eq. 43 slope
    plateau_guard_s: 1.5             # [S] static error taken > 1.5 s away from the steps
    tracking_rms: [10.0e-6, 0.0, 0.0]     # [S] z random reference, 10 um RMS
    tracking_offset: [40.0e-6, 0.0, 0.0]  # [S] about mid-stroke (the APA range is not symmetric)
    tracking_f_min_hz: 1.0
    tracking_f_max_hz: 25.0          # [R] Fig. 16 axis
    tracking_f_step_hz: 1.0
    tracking_rolloff_hz: 20.0        # [R/S] "fast tracking applications (20 Hz)"
    tracking_fade_s: 1.0
    tracking_settle_s: 2.0
    tracking_measure_s: 4.0
    tracking_seed: 5
    report_frequencies_hz: [2.0, 5.0, 10.0, 15.0, 20.0, 25.0]
    oma_duration_s: 20.0             # [S] simulated OMA record
    oma_excitation_rms: [1.0, 0.02, 0.02]  # [S] random F_z, Gamma_x, Gamma_y per sample
    oma_segment: 16384               # [S] Welch segment (1.6 s, 0.6 Hz bins)
