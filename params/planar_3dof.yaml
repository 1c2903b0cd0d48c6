# Planar 3-DOF nanopositioner (paper 000): ROS 2 params-file format.
# Units SI. Values marked CALIBRATED were fitted to the paper (docs/planar_3dof.md).
stage_sim:
  ros__parameters:
    k_pr: 43.196e6                   # CALIBRATED external preload stiffness [N/m] (Table 5 1st DLM)
    modal_damping: 0.02              # modal damping ratio [-] (typical monolithic Al flexure)
    thermal_drift_m_per_sqrt_s: 7.0e-9   # CALIBRATED random-walk drift [m/sqrt(s)] (Table 7 homing ∝ √T)
    substeps: 10                     # physics steps per 1.24 kHz control period
    seed: 1
    publish_clock: false             # node suite: own /clock (then start the others with use_sim_time)
    real_time_factor: 1.0            # node suite: simulated s per wall s
    ppca:
      closed_loop_stroke_m: 45.0e-6
      stiffness_n_per_m: 19.0e6
      voltage_min_v: -20.0
      voltage_max_v: 120.0
      open_loop_gain_m_per_v: 4.95e-7
      capacitance_f: 4.5e-6
      hysteresis_fraction: 0.12
      hysteresis_span_v: 100.0
      hysteresis_operators: 20
      creep_gamma_per_decade: 0.015
      creep_t_min_s: 0.1
      creep_t_max_s: 1000.0
      sgs_noise_rms_m: 0.1e-9
      sgs_drift_m_per_sqrt_s: 2.0e-12
      servo_bandwidth_hz: 200.0
      amplifier_bandwidth_hz: 3000.0
    probe:
      name: D-E20.200
      range_m: 200.0e-6
      zero_offset_m: 100.0e-6
      bandwidth_hz: 3000.0
      noise_rms_m: 40.0e-9           # CALIBRATED to Table 8's noise-limited ≈40 nm precision
      adc_bits: 16
controller:
  ros__parameters:
    kp: 1.2                          # [m/m]  paper 000
    ki: 100.0                        # [1/s]  paper 000
    kd: 0.005                        # [s]    paper 000
    derivative_filter_hz: 30.0       # our addition (see docs/planar_3dof.md)
    output_lowpass_hz: 40.0          # our addition: keeps the 280 Hz modes out of the loop
    rate_hz: 1240.0                  # dSPACE DS1104 sampling
    mode: closed                     # closed | semi_closed (controller node)
    stale_periods: 25                # no new pose for 25 periods (20 ms) → hold
    max_offset_m: 90.0e-6            # set-points farther from home are rejected
    max_rotation_rad: 3.0e-3
    # Limits (issue 16, 17; docs/limits.md). Hard limits above may be lowered live, never raised.
    slew_rate: [1.0e-3, 1.0e-3, 0.05]        # reference slew-rate limit x, y [m/s], theta_z [rad/s]
    soft_min: [-90.0e-6, -90.0e-6, -3.0e-3]  # soft limits per axis x, y [m], theta_z [rad]
    soft_max: [90.0e-6, 90.0e-6, 3.0e-3]
    on_target_window: [0.2e-6, 0.2e-6, 10.0e-6]  # on target: |error| within x, y [m], theta_z [rad] ...
    settle_time_s: 0.02                      # ... for this long [s]
    divergence_error: [30.0e-6, 30.0e-6, 1.0e-3] # guard: tracking error x, y [m], theta_z [rad] ...
    divergence_periods: 25                   # ... for this many periods in a row -> safe state (home)
    min_gain_margin: 1.2                     # live gains need this gain margin in the loop model [-]
    model_delay_periods: 2                   # node-chain delay of the loop model [periods]
    stroke_margin_m: 0.5e-6                  # set-points must leave this much of every PPCA stroke [m]
    command_margin_m: 5.0e-6                 # task command clamped to |xy| <= max_offset_m - this [m]
