rosbag2_bagfile_information:
  version: 6
  storage_identifier: mcap
  starting_time:
    nanoseconds_since_epoch: 1797562751626632409
  duration:
    nanoseconds: 102525134209
  message_count: 111272
  topics_with_message_count:
    - topic_metadata:
        name: /diagnostics
        type: diagnostic_msgs/msg/DiagnosticArray
        serialization_format: cdr
        offered_qos_profiles: |-
          - history: 3
            depth: 0
            reliability: 1
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
          - history: 3
            depth: 0
            reliability: 1
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
          - history: 3
            depth: 0
            reliability: 1
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
      message_count: 210
    - topic_metadata:
        name: /planar_3dof/joint_states
        type: sensor_msgs/msg/JointState
        serialization_format: cdr
        offered_qos_profiles: |-
          - history: 3
            depth: 0
            reliability: 2
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
      message_count: 6450
    - topic_metadata:
        name: /planar_3dof/pose
        type: geometry_msgs/msg/PoseStamped
        serialization_format: cdr
        offered_qos_profiles: |-
          - history: 3
            depth: 0
            reliability: 2
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
      message_count: 64445
    - topic_metadata:
        name: /planar_3dof/setpoint
        type: geometry_msgs/msg/PoseStamped
        serialization_format: cdr
        offered_qos_profiles: |-
          - history: 3
            depth: 0
            reliability: 1
            durability: 2
            deadline:
              sec: 2147483647
              nsec: 4294967295
            lifespan:
              sec: 2147483647
              nsec: 4294967295
            liveliness: 1
            liveliness_lease_duration:
              sec: 2147483647
              nsec: 4294967295
            avoid_ros_namespace_conventions: false
      message_count: 40167
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - planar_circle_8um_s_open_loop_0.mcap
  files:
    - path: planar_circle_8um_s_open_loop_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1797562751626632409
      duration:
        nanoseconds: 102525134209
      message_count: 111272
  custom_data:
    flexstage_cache_peak_bytes: '9124'
    flexstage_dropped_messages: '0'
    git_revision: unknown
    params: |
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
    recorder: flexstage recorder node (DDS, raw CDR)
    run: planar_3dof circle 50 um at 8 um/s, open_loop loop, node suite (scripts/record_reference_bags.sh)
    seed: '1'
    stage: planar_3dof
    urdf: |
        <?xml version="1.0"?>
        <!-- Generated by tools/gen_planar_3dof_urdf.py: edit the script, not this file. -->
        <!-- Paper 000: planar 3-DOF 3RRR nanopositioner, three two-level lever amplifiers, 21 circular hinges. -->
        <!-- Tree joints carry the spanning tree; flexstage:loop_joint closes the loops (urdfdom/RViz ignore it). -->
        <robot name="planar_3dof" xmlns:flexstage="https://flexstage.dev/urdf">
          <link name="base"/>
          <!-- chain 1 -->
          <link name="ppca_1"><inertial><origin xyz="0 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial></link>
          <joint name="ppca_1" type="prismatic"><parent link="base"/><child link="ppca_1"/><origin xyz="0.0859786011 -0.0988347893 0" rpy="0 0 2.50254648"/><axis xyz="1 0 0"/><limit lower="0.0" upper="4.5e-05" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <link name="lever1_1"/>
          <flexstage:beam link="lever1_1" material="AA7075-T651" height="0.008152" width="0.012"/>
          <joint name="hinge_a1" type="revolute"><parent link="base"/><child link="lever1_1"/><origin xyz="0.0901536119 -0.0932161342 0" rpy="0 0 2.50254648"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_a1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_k1" type="revolute" parent="ppca_1" child="lever1_1"><origin xyz="0 -0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_k1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="link_bc_1"/>
          <flexstage:beam link="link_bc_1" material="AA7075-T651" height="0.0046" width="0.012"/>
          <joint name="hinge_b1" type="revolute"><parent link="lever1_1"/><child link="link_bc_1"/><origin xyz="3.55271368e-18 0.0455 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_b1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="lever2_1"/>
          <flexstage:beam link="lever2_1" material="AA7075-T651" height="0.007913" width="0.012"/>
          <joint name="hinge_A1" type="revolute"><parent link="base"/><child link="lever2_1"/><origin xyz="0 -0.117298 0" rpy="0 0 2.50254648"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_A1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_c1" type="revolute" parent="link_bc_1" child="lever2_1"><origin xyz="0.058 3.55271368e-18 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_c1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="slave_1"/>
          <flexstage:beam link="slave_1" material="AA7075-T651" height="0.006" width="0.012"/>
          <joint name="hinge_B1" type="revolute"><parent link="lever2_1"/><child link="slave_1"/><origin xyz="0 -0.0552 0" rpy="0 0 -0.764854442"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_B1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="plate"><inertial><origin xyz="0 0 0"/><mass value="0.07672"/><inertia ixx="8.232e-05" ixy="0" ixz="0" iyy="8.232e-05" iyz="0" izz="8.232e-05"/></inertial></link>
          <!-- plate frame at its centre p; hinge_C1 places it -->
          <joint name="hinge_C1" type="revolute"><parent link="slave_1"/><child link="plate_hinge_C1"/><origin xyz="0.0552 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <link name="plate_hinge_C1"/>
          <joint name="plate_mount" type="fixed"><parent link="plate_hinge_C1"/><child link="plate"/><origin xyz="0.022245923 0.0203400924 0" rpy="0 0 -1.73769203"/></joint>
          <flexstage:flexure joint="hinge_C1" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <!-- chain 2 -->
          <link name="ppca_2"><inertial><origin xyz="0 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial></link>
          <joint name="ppca_2" type="prismatic"><parent link="base"/><child link="ppca_2"/><origin xyz="0.0426041378 0.123877047 0" rpy="0 0 -1.68624373"/><axis xyz="1 0 0"/><limit lower="0.0" upper="4.5e-05" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <link name="lever1_2"/>
          <flexstage:beam link="lever1_2" material="AA7075-T651" height="0.008152" width="0.012"/>
          <joint name="hinge_a2" type="revolute"><parent link="base"/><child link="lever1_2"/><origin xyz="0.0356507343 0.124683385 0" rpy="0 0 -1.68624373"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_a2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_k2" type="revolute" parent="ppca_2" child="lever1_2"><origin xyz="-0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_k2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="link_bc_2"/>
          <flexstage:beam link="link_bc_2" material="AA7075-T651" height="0.0046" width="0.012"/>
          <joint name="hinge_b2" type="revolute"><parent link="lever1_2"/><child link="link_bc_2"/><origin xyz="-8.8817842e-18 0.0455 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_b2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="lever2_2"/>
          <flexstage:beam link="lever2_2" material="AA7075-T651" height="0.007913" width="0.012"/>
          <joint name="hinge_A2" type="revolute"><parent link="base"/><child link="lever2_2"/><origin xyz="0.101583048 0.058649 0" rpy="0 0 -1.68624373"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_A2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_c2" type="revolute" parent="link_bc_2" child="lever2_2"><origin xyz="0.058 1.24344979e-17 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_c2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="slave_2"/>
          <flexstage:beam link="slave_2" material="AA7075-T651" height="0.006" width="0.012"/>
          <joint name="hinge_B2" type="revolute"><parent link="lever2_2"/><child link="slave_2"/><origin xyz="-5.32907052e-18 -0.0552 0" rpy="0 0 -0.764854442"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_B2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_C2" type="revolute" parent="slave_2" child="plate"><origin xyz="0.0552 3.55271368e-18 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_C2" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <!-- chain 3 -->
          <link name="ppca_3"><inertial><origin xyz="0 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial></link>
          <joint name="ppca_3" type="prismatic"><parent link="base"/><child link="ppca_3"/><origin xyz="-0.128582739 -0.0250422581 0" rpy="0 0 0.408151373"/><axis xyz="1 0 0"/><limit lower="0.0" upper="4.5e-05" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <link name="lever1_3"/>
          <flexstage:beam link="lever1_3" material="AA7075-T651" height="0.008152" width="0.012"/>
          <joint name="hinge_a3" type="revolute"><parent link="base"/><child link="lever1_3"/><origin xyz="-0.125804346 -0.031467251 0" rpy="0 0 0.408151373"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_a3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_k3" type="revolute" parent="ppca_3" child="lever1_3"><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_k3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="link_bc_3"/>
          <flexstage:beam link="link_bc_3" material="AA7075-T651" height="0.0046" width="0.012"/>
          <joint name="hinge_b3" type="revolute"><parent link="lever1_3"/><child link="link_bc_3"/><origin xyz="-7.10542736e-18 0.0455 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_b3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="lever2_3"/>
          <flexstage:beam link="lever2_3" material="AA7075-T651" height="0.007913" width="0.012"/>
          <joint name="hinge_A3" type="revolute"><parent link="base"/><child link="lever2_3"/><origin xyz="-0.101583048 0.058649 0" rpy="0 0 0.408151373"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_A3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_c3" type="revolute" parent="link_bc_3" child="lever2_3"><origin xyz="0.058 -3.55271368e-18 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_c3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <link name="slave_3"/>
          <flexstage:beam link="slave_3" material="AA7075-T651" height="0.006" width="0.012"/>
          <joint name="hinge_B3" type="revolute"><parent link="lever2_3"/><child link="slave_3"/><origin xyz="1.42108547e-17 -0.0552 0" rpy="0 0 -0.764854442"/><axis xyz="0 0 1"/><limit lower="-0.01" upper="0.01" effort="100" velocity="0.1"/><dynamics damping="0" friction="0"/></joint>
          <flexstage:flexure joint="hinge_B3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <flexstage:loop_joint name="hinge_C3" type="revolute" parent="slave_3" child="plate"><origin xyz="0.0552 -3.55271368e-18 0" rpy="0 0 0"/><axis xyz="0 0 1"/></flexstage:loop_joint>
          <flexstage:flexure joint="hinge_C3" kind="circular_notch" material="AA7075-T651" radius="0.0025" thickness="0.0009374" width="0.012"/>
          <!-- capacitive probes (PI D-E20.200) as sensor frames on the base; x axis = measuring direction.
               Probe 1 measures x; probes 2 and 3 measure y, PROBE_SPAN apart along x (Eqs. 2-3). -->
          <link name="probe_1"/>
          <joint name="probe_1_mount" type="fixed"><parent link="base"/><child link="probe_1"/><origin xyz="-0.04 0 0" rpy="0 0 0"/></joint>
          <link name="probe_2"/>
          <joint name="probe_2_mount" type="fixed"><parent link="base"/><child link="probe_2"/><origin xyz="-0.025 -0.04 0" rpy="0 0 1.57079633"/></joint>
          <link name="probe_3"/>
          <joint name="probe_3_mount" type="fixed"><parent link="base"/><child link="probe_3"/><origin xyz="0.025 -0.04 0" rpy="0 0 1.57079633"/></joint>
        </robot>
