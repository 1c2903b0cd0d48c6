# The nominal model a user writes for the EMPS axis (docs/emps.md): a rigid mass on a force
# drive under the stated position controller, replayed in closed loop from aux:reference.
# Known from the data set's description: the drive gain and the controller. Not known: the
# moving mass (carriage + screw + rotor inertia referred to the carriage) and everything that
# resists motion. The nominal mass is a round 100 kg guess of that order, not a value read off
# the published identification; `discover` offers `mass_error` to correct it, and
# `viscous_friction`, `coulomb_friction` and `force_offset` for the forces left out.
#
#   flexstage discover --stage data/emps/emps_nominal.yaml --data data/emps/emps_estimation.csv \
#     --write-params emps_extended.yaml --validate data/emps/emps_validation_pulses.csv
discovery_model:
  id: emps
  description: "EMPS prismatic axis (DC motor + screw + carriage), rigid mass on a force drive, stated P/PI-velocity controller re-run from the reference; nominal mass a 100 kg guess, no friction, no offset"
  actuators:
    # The drive: its command cmd:drive [V] is the controller output. (`gain` is the open-loop
    # replay's displacement per volt and is not used by the closed-loop replay.)
    - name: drive
      cmd_unit: V
      gain: 1.0
  sensors:
    # The controller output, recorded as cmd:drive [V]: the measured output the model is
    # fitted on (the DIDIM criterion). The encoder meas:encoder [m] is the loop's position
    # sensor (closed_loop.position_sensor): it gives the replay's initial state and is
    # reported, not fitted, because the controller law makes the command residual contain
    # the position residual (x k_p k_v = 39 kV/m); fitting both would count it twice.
    - name: drive
      unit: V
  # One coordinate, the carriage position, moved one to one by the drive (the generic
  # kinematics are not used by the closed-loop replay).
  pose: [q]
  jacobian: [[1.0]]
  sensor_matrix: [[0.0]]
  closed_loop:
    reference: reference            # aux:reference [m], the position set-point q_ref
    # aux:force_pulses of the pulses record: recorded in the column labelled [N], but the
    # record's cmd:drive is the control law plus 1.014 x that column (4.7 mV RMS residual):
    # the pulses were injected into the drive command, 1 V per unit (docs/emps.md).
    command_disturbance: force_pulses
    command_disturbance_gain: 1.0
    position_sensor: encoder
    drive_gain_n_per_cmd: 35.15     # g_tau [N/V], data set description
    mass_kg: 100.0                  # nominal guess (see above)
    controller:                     # nu = kp*kv*(q_ref - q) - kv*qdot_hat, data set description
      kp_per_s: 160.18
      kv_per_m_per_s: 243.45
      # qdot_hat(k) = (q_f(k) - q_f(k-1))/dt, q_f(k) = 0.5 q(k) + 0.5 q(k-1)
      velocity_filter: [0.5, 0.5]
    substeps: 10                    # plant integration steps per 1 ms sample
    coulomb_smoothing_m_per_s: 0.001  # F_c tanh(qdot/v_s): v_s = 1 mm/s
