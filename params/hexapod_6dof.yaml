# Paper 002: rigid 6-DOF hydraulic hexapod and its CNC fine-feed use (stage id hexapod_6dof).
# ROS 2 params-file format; namespace /hexapod_6dof. SI units throughout (Pa, m, s, rad).
# Sources and reasoning for every value: docs/hexapod_6dof.md.
# [R] read in the paper, [S] our choice (stated why in the docs), [C] calibrated to a paper number.

stage_sim:
  ros__parameters:
    seed: 2001                       # ChaCha8 seed of the real platform and its noise
    geometry_error_rms_m: 0.3e-3     # [S] leg-end coordinates of the real platform vs Table 1 (welded construction)
    influence: [-0.02688, 0.0114, -0.00706, 0.00681]   # [R] a, b, c, d the real platform has (the paper's FE)
    platform_damping_ratio: 0.02     # [S] modal damping of the six platform modes
    valve_gain_error_rms: 0.005      # [S] static gain error of each valve: actual vs given pressure
    valve_nonlinearity_rms: 0.003    # [C] valve characteristic vs linear: the paper's "deviations of the actual pressures"
    valve_nonlinearity_period_pa: 120.0e5   # [S] smooth: one period per 120 bar of pressure
    gauge_noise_rms_pa: 5.0e3        # [S] pressure gauge noise, 0.05 bar
    probe_noise_rms_m: 15.0e-9       # [S] docs/papers.md 3(g): 10-20 nm
    probe_range_m: 200.0e-6          # [S] +-100 um about the rest position
    probe_bandwidth_hz: 300.0        # [S]
    lvdt_noise_rms_m: 10.0e-9        # [S] Mahr 1301 + Militron 1202D, 0.01 um resolution class
    lvdt_range_m: 100.0e-6           # [S] -10 .. 90 um
    lvdt_bandwidth_hz: 300.0         # [S]
    # node set (flexstage launch hexapod_6dof; nodes/src/hexapod), stepped at controller.sample_time_s:
    publish_clock: false             # publish /clock with the simulated time
    real_time_factor: 1.0            # simulated seconds per wall second

hydraulic_valve_driver:
  ros__parameters:
    dac_bits: 12                     # [S] PC DAC
    dac_range_v: 10.0                # [S] 0-10 V
    driver_gain_a_per_v: 10.0        # [R] W3 = 10 A/V (E-MI-AC driver)
    valve_gain_pa_per_a: 2.5e5       # [S] so that the DAC's 10 V is the 250 bar relief
    valve_t1_s: 0.0                  # 0 = T1, T2 identified from the paper's step (Prony): 0.1343 s, 0.1443 s
    valve_t2_s: 0.0
    relief_pressure_pa: 250.0e5      # [R] 250 bar: highest pressure of the paper's identification
    leg:
      kp_m_per_pa: 9.187e-13         # [R] k_p = 0.09187 um/bar (Eq. 1, nominal; leg 1 measures 0.1430)
      hysteresis_fraction: 0.0224    # [R] leg 1: (0.1430 - 0.1398)/0.1430
      rising_offset_m: -0.82e-6      # [R] leg 1 rising branch intercept
      falling_offset_m: -0.80e-6     # [R] leg 1 falling branch intercept
      transition_pa: 10.0e5          # [S] 10 bar to move onto the other branch after a reversal
      pressure_max_pa: 250.0e5       # [R] 0-250 bar; beyond is refused
    # node set: the driver runs the leg loops (PI on the LVDTs) and its watchdog
    watchdog_periods: 20             # [S] 20 ms without a leg reference -> safe state
    hold_s: 0.5                      # [S] last pressure demand held
    ramp_s: 2.0                      # [S] then ramped to 0 bar

controller:
  ros__parameters:
    sample_time_s: 1.0e-3            # [S] T0 (docs/papers.md 3(g): 1-10 ms)
    crossover_rad_s: 11.0            # [R] Fig. 13: 0 dB at about 11 1/s
    phase_margin_deg: 50.0           # [R] Fig. 13: about 50 deg
    w_max_tracking_error: 0.5        # [S] w_max = frequency where the leg loop leaves half of a command uncorrected
    bias_pressure_pa: 125.0e5        # [S] legs work about mid-range so the platform can move both ways
    travel_margin_pa: 15.0e5         # [S] pressure kept free at each end of the range
    # node set: outer pose loop on the six probes around the leg loops
    pose_gain_per_s: 2.0             # [S] integral gain, well below the 11 rad/s leg crossover
    stale_periods: 50                # no pose for 50 ms -> hold
    max_translation_m: 5.0e-6        # [S] accepted set-points from home (legs at bias_pressure)
    max_rotation_rad: 5.0e-5         # [S]
    coarse_correction: false         # add the coarse axis' measured error (fine feed, Sec. 7)
    # node set, limits (docs/limits.md): set-points need every leg travel_margin_pa inside its stroke
    assumed_delay_periods: 10        # [S] node-chain delay of the pose loop the pose_gain_per_s check assumes (10 ms)
    min_gain_margin: 1.2             # [S] gain margin live pose_gain_per_s must keep in the loop model
    slew_rate: [20.0e-6, 20.0e-6, 20.0e-6, 200.0e-6, 200.0e-6, 200.0e-6]   # [S] reference slew x, y, z, roll, pitch, yaw
    on_target_window: [0.1e-6, 0.1e-6, 0.1e-6, 1.0e-6, 1.0e-6, 1.0e-6]  # [S] on target within this
    settle_time_s: 0.05              # [S] ... for this long
    divergence_error: [5.0e-6, 5.0e-6, 5.0e-6, 50.0e-6, 50.0e-6, 50.0e-6]  # [S] tracking error that counts as diverging
    divergence_periods: 200          # [S] ... for 200 ms: trip to home (legs at bias_pressure_pa)
    saturation_error: [1.0e-6, 1.0e-6, 1.0e-6, 10.0e-6, 10.0e-6, 10.0e-6]  # [S] error that counts while the command or a leg is clamped
    saturation_periods: 1000         # [S] ... clamped for 1 s: trip to home (following error)

kinematics:
  ros__parameters:
    mapping: fe                      # pose -> legs: "fe" R_d,real = K^-1 R_d (Eq. 18) or "nominal" R_d

cnc_coarse_axis:
  ros__parameters:
    seed: 17
    pitch_cumulative: [20.0e-6, -15.0e-6, 0.0]    # [S] ball-screw cumulative pitch error [m/m]
    cyclic_amplitude_m: [3.5e-6, 3.15e-6, 0.0]    # [C] cyclic pitch error amplitude (C5-class screw: 8 um p-p per turn)
    screw_lead_m: [5.0e-3, 5.0e-3, 5.0e-3]        # [S] screw lead = cyclic error period
    cyclic_phase_rad: [0.0, 1.0, 0.0]             # [S]
    backlash_m: [6.5e-6, 5.5e-6, 0.0]             # [C] lost motion at reversals
    kv_per_s: [25.0, 30.0, 30.0]                  # [S] position-loop gains (mismatch -> 45 deg ellipse)
    velocity_feedforward: 0.95                    # [S] servo velocity feedforward: following error 5 % of v/K_v
    glitch_amplitude_m: [5.3e-6, 4.5e-6, 0.0]     # [C] quadrant glitch peak
    glitch_time_s: [0.05, 0.05, 0.05]             # [S] time from reversal to the glitch peak
    non_repeatable_rms_m: 0.15e-6                 # [S] vibration/thermal, per axis
    non_repeatable_tau_s: 0.5                     # [S]
    scale_resolution_m: 0.1e-6                    # [S] linear scales measuring the table
    scale_noise_rms_m: 20.0e-9                    # [S]
    latency_s: 4.0e-3                             # [S] scale reading -> fine-stage controller
    enabled: true                                 # node set: run the fine_feed circle, repeated
    publish_every: 10                             # node set: publish every 10th 1 ms step

fine_feed:
  ros__parameters:
    radius_m: 25.0e-3                # [S] R0 (docs/papers.md 3(g))
    feed_m_per_s: 1.0e-2             # [C] f = 600 mm/min (not given; with the error amplitudes it sets 14.25 um uncorrected)
    start_angle_rad: -0.7853981633974483  # [S] start between quadrants
    lead_in_revolutions: 0.25        # [S]
    warmup_s: 20.0                   # [S] legs held at the operating pressure before the feed
    workpiece_point_m: [0.0, 0.0, 0.08]   # [S] cut point: 25 mm above the platform top
    distortion_delta: 1.0e-4         # [S] delta: 2.5 um on R0 = 25 mm (docs/papers.md 3(g))
    distortion_phi0_rad: 0.0         # [S]
    roundness_bins: 720              # [S] 0.5 deg cells
    roundness_cutoff_upr: 50.0       # [S] Talyrond 1-50 UPR Gaussian
    better_valve_speedup: 5.0        # [S] "better valve loop": 5x valve natural frequency and crossover
    record_every: 10                 # [S] keep every 10th 1 ms sample
    feedforward_smoothing_s: 0.02    # [S] zero-phase Gaussian on the learned error map before differentiating

identification:
  ros__parameters:
    max_pressure_pa: 250.0e5         # [R] p5 = 0-250 bar (Fig. 15)
    levels: 11                       # [S] 0, 25, ..., 250 bar and back down
    ramp_s: 2.0                      # [S] raised-cosine ramp between levels (a step overshoots 13.5 %)
    hold_s: 1.5                      # [S] valve settles in ~1 s
    average_s: 0.5                   # [S]
    prediction_pressures_pa: [40.0e5, 80.0e5, 120.0e5, 160.0e5, 200.0e5]   # [R] Fig. 16: 40-200 bar
    prediction_min_share: 0.1        # [S] readings below 10 % of the pattern's largest are not compared
