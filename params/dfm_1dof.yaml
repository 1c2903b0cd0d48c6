# Paper 003: 1-DOF double flexural manipulator with voice-coil drive (stage id dfm_1dof).
# ROS 2 params-file format; namespace /dfm_1dof. SI units throughout.
# Sources and reasoning for every value: docs/dfm_1dof.md.
# [R] read in the paper, [S] our choice (stated why in the docs), [C] calibrated to a paper number.

stage_sim:
  ros__parameters:
    # [C] modal damping of both mechanical modes with the coil open: the paper's free decay,
    # delta = 0.218308 -> zeta = delta / sqrt(4 pi^2 + delta^2) = 0.034724.
    mechanical_damping_ratio: 0.034724
    # [S] optical encoder, one count [m] (0.5 um; docs/papers.md 4(f) suggests 0.1-1 um).
    encoder_resolution: 0.5e-6
    # Seed of the amplifier current noise (ChaCha8); same seed -> bit-identical runs.
    seed: 3
    # Node set only (flexstage launch dfm_1dof): publication rate [Hz], /clock, sim speed.
    rate_hz: 2000.0
    publish_clock: false
    real_time_factor: 1.0
    # Node set only, an injected effect for discover's tests (0 = the paper's stage): Coulomb
    # friction of a guide or cable drag on the motion head F*tanh(v/v_s) [N], v_s [m/s].
    guide_friction_n: 0.0
    guide_friction_velocity: 1.0e-4

vcm_driver:
  ros__parameters:
    dac_gain: 10.0            # [R] DS1104 DAC: 1 V in ControlDesk -> 10 V out [V/V]
    dac_range: 10.0           # [R] DS1104 DAC range +-10 V [V]
    dac_bits: 16              # [R] DS1104 DAC resolution [bit]
    amplifier_gain: 2.0       # [R] LCAM transconductance [A/V]
    current_limit: 1.0        # [S] amplifier current limit [A] (68.9 N; full travel needs 6.5 N)
    # [C] amplifier output resistance [ohm]: back-EMF damping K_f*K_b/R_out = 0.694 N s/m
    # raises the driven primary-mode damping from 0.0347 (decay) to 0.0479 (G(s)).
    output_resistance: 6845.0
    current_noise_rms: 1.0e-5 # [S] output current noise per 100 us sample [A]
    force_constant: 68.9      # [R] VCM force constant [N/A]
    back_emf_constant: 68.9   # [S] = K_f in SI for an ideal VCM [V s/m]
    # Node set only: loop rate [Hz]; periods without a command before zero current.
    rate_hz: 2000.0
    watchdog_periods: 20

controller:
  ros__parameters:
    sample_time: 1.0e-4       # [S] DS1104 loop at 10 kHz [s]
    loop_delay_samples: 1     # [S] command from sample k written to the DAC at k+1
    derivative_filter_ratio: 10.0  # [S] derivative low-pass T_d/N
    # Node set only: the DDS node chain runs at rate_hz [Hz] and tunes itself by ZN at
    # start-up with assumed_delay_periods of loop delay, unless kp/ki/kd are given
    # ([N/m], [N/(m s)], [N s/m]); stale_periods without a pose -> hold.
    rate_hz: 2000.0
    assumed_delay_periods: 3
    kp: 0.0
    ki: 0.0
    kd: 0.0
    stale_periods: 20
    # Limits (docs/limits.md): set-points beyond max_offset_m [m] (never raised live), outside
    # soft_min..soft_max [m] or within stroke_margin_m [m] of the ±travel stroke are refused;
    # the reference slews at slew_rate [m/s]; on target within on_target_window [m] for
    # settle_time_s [s]; a tracking error above divergence_error [m] for divergence_periods
    # trips to the safe state (coil current zero); live gains need min_gain_margin [-] in the
    # loop model with assumed_delay_periods of delay.
    max_offset_m: 10.0e-3
    stroke_margin_m: 0.25e-3
    slew_rate: 0.05
    soft_min: -10.0e-3
    soft_max: 10.0e-3
    on_target_window: 2.0e-6
    settle_time_s: 0.02
    # [S] 3 mm: the node set's ZN-tuned loop lags a reference moving at slew_rate by about
    # 1 mm on a 3 mm move and by up to 1.75 mm when the reference reverses (a set-point
    # flood); 1 mm tripped healthy moves (docs/limits.md). A runaway still trips in 25 ms.
    divergence_error: 3.0e-3
    divergence_periods: 50
    min_gain_margin: 1.2

sensor_fusion:
  ros__parameters:
    rate_hz: 2000.0           # node set only: encoder -> pose [Hz]

kinematics:
  ros__parameters:
    rate_hz: 2000.0           # node set only: force -> coil current [Hz]

identification:
  ros__parameters:
    static_forces: [-5.0, -2.5, 2.5, 5.0]   # [R] Table 1 [N]
    static_settle_time: 12.0                # [S] [s] (10 time constants of the decay)
    static_average_time: 1.0                # [S] [s]
    decay_initial_deflection: 5.0e-3        # [S] [m]
    decay_duration: 3.0                     # [S] [s] (~11 periods)
    sweep_force_amplitude: 0.08             # [R]/[S] the paper's "0.08", read as newtons [N]
    sweep_f_min: 1.0                        # [R] [Hz]
    sweep_f_max: 70.0                       # [R] [Hz]
    sweep_points: 30                        # [S] log-spaced
    sweep_refine_points: 12                 # [S] within +-10 % of the coarse peak
    sweep_settle_time: 5.0                  # [S] [s] (6 decay time constants)
    sweep_measure_time: 1.0                 # [S] [s], whole periods
    zn_kick: 5.0e-4                         # [S] P-loop setpoint step [m]
    zn_window: 1.5                          # [S] [s]
    zn_tolerance: 1.0e-3                    # [S] relative bracket width
    scan_slow_amplitude: 500.0e-6           # [R] Fig. 11 [m]
    scan_slow_frequency: 0.75               # [R] Fig. 11 [Hz]
    scan_fast_amplitude: 3000.0e-6          # [R] Fig. 12 [m]
    scan_fast_frequency: 5.0                # [R] Fig. 12 [Hz]
    scan_settle_time: 3.0                   # [S] [s] before the error is evaluated
    scan_measure_periods: 3                 # [S] periods evaluated
