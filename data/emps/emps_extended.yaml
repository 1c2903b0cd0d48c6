discovery_model:
  id: emps
  description: EMPS prismatic axis (DC motor + screw + carriage), rigid mass on a force drive, stated P/PI-velocity controller re-run from the reference; nominal mass a 100 kg guess, no friction, no offset
  actuators:
  - name: drive
    cmd_unit: V
    gain: 1.0
    mode_hz: 0.0
    mode_zeta: 0.0
  sensors:
  - name: drive
    unit: V
    noise_rms: 0.0
  pose:
  - q
  jacobian:
  - - 1.0
  sensor_matrix:
  - - 0.0
  geometry_directions: []
  geometry_parameter: ''
  misalignment_rows: []
  effects:
  - id: coulomb_friction
    component: drive
    form: axis_coulomb
    v_s_m_per_s: 0.001
    params:
    - 20.63956397503319
  - id: viscous_friction
    component: drive
    form: axis_viscous
    params:
    - 199.90141311362459
  - id: force_offset
    component: drive
    form: axis_offset
    params:
    - -3.090758565319605
  - id: mass_error
    component: drive
    form: axis_mass
    params:
    - -4.877402673852821
  closed_loop:
    reference: reference
    command_disturbance: force_pulses
    command_disturbance_gain: 1.0
    position_sensor: encoder
    drive_gain_n_per_cmd: 35.15
    mass_kg: 100.0
    controller:
      kp_per_s: 160.18
      kv_per_m_per_s: 243.45
      velocity_filter:
      - 0.5
      - 0.5
    substeps: 10
    coulomb_smoothing_m_per_s: 0.001
