<?xml version="1.0"?>
<!--
  Paper 001 (Rodriguez-Fortun et al. 2012): three-axis (z, theta_x, theta_y) tripod platform,
  three actuation lines at 120 deg driven by Cedrat APA 120ML. Every number below and where it
  comes from: docs/tripod_3axis.md.

  Frames: base at the bottom plate centre, z up (REP 103). Line i lies in the vertical plane
  through the platform centre at azimuth phi_i (a: 180 deg, b: 60 deg, c: -60 deg, the order of
  the columns of the paper's T_f, Appendix A). In each line's frame (yaw phi_i) x points radially
  outwards, y tangentially, z up. All principal flexure axes are the line's y axis.

  One actuation line (radii from the platform axis, heights above the base):
    P1  flexure_1  r 220 mm, z 10 mm   base -> beam_outer           (horizontal beam, outer end)
        apa        r 190 mm, z 10 mm   beam_outer -> beam_inner     (APA 120ML between unions
                                                                     Pp1 r 212 mm, Pp2 r 168 mm;
                                                                     prismatic, value = the
                                                                     APA's own elongation
                                                                     delta_p - F1/k_p (what its
                                                                     strain gauge reads),
                                                                     extension pushes inwards)
    P2  flexure_2  r 160 mm, z 10 mm   beam_inner -> lever          (loop joint)
    P3  flexure_3  r 160 mm, z 50 mm   base -> lever                (pivot; input arm a = 40 mm)
    P4  flexure_4  r 120 mm, z 10 mm   lever -> pillar              (output arm b = 40 mm;
                                                                     40 mm below the pivot)
    P5  flexure_5  r 120 mm, z 50 mm   pillar -> platform           (loop joint, 2-DOF hinge;
                                                                     pillar L3 = 40 mm; the
                                                                     attachment plane is at
                                                                     pivot height)
  The platform (z, theta_x, theta_y) is a chain of three virtual joints from the base so that
  joint_states carry the principal DOF; the restricted DOF (x, y, theta_z) are not joints.

  Flexure stiffness: paper 001 Table 2 (k_b principal, k_b2 third direction, k_t torsion, k_a
  axial); k_s (transverse translation of the lumped hinge) is our assumption, = k_a. The
  torsion axis of flexures 1, 2 is the beam, of 4, 5 the pillar, of 3 the vertical.
  apa_mount: the APA shell with its unions p1, p2 in the directions other than its axis (the
  paper gives no values; assumptions, docs/tripod_3axis.md). The axial stiffness k_p of the APA
  is an actuator parameter (params/tripod_3axis.yaml, apa_driver).

  Masses: line parts are aluminium estimates; the platform's mass and inertias are calibrated
  to Table 3 (mechanical model 185/202/211 Hz), see the docs.
-->
<robot name="tripod_3axis" xmlns:flexstage="https://flexstage.dev/urdf">
  <material name="aluminium"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="steel"><color rgba="0.55 0.57 0.6 1"/></material>
  <material name="piezo"><color rgba="0.2 0.2 0.2 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 -0.005"/><geometry><cylinder radius="0.235" length="0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <!-- principal DOF of the platform (virtual joints; the platform frame is at the attachment plane) -->
  <link name="platform_z_carrier"/>
  <link name="platform_tilt_carrier"/>
  <link name="platform">
    <!-- calibrated to Table 3: equivalent to a pocketed aluminium plate of about 338 x 309 x 11 mm -->
    <inertial><origin xyz="0 0 0"/><mass value="2.68811"/><inertia ixx="0.0213994" ixy="0" ixz="0" iyy="0.0256766" iyz="0" izz="0.0470218"/></inertial>
    <visual><origin xyz="0 0 0.0055"/><geometry><box size="0.338 0.309 0.011"/></geometry><material name="steel"/></visual>
  </link>
  <joint name="platform_z" type="prismatic"><parent link="base"/><child link="platform_z_carrier"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2e-05" upper="0.0001" effort="1000" velocity="0.1"/></joint>
  <joint name="platform_theta_x" type="revolute"><parent link="platform_z_carrier"/><child link="platform_tilt_carrier"/><origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.002" upper="0.002" effort="100" velocity="0.1"/></joint>
  <joint name="platform_theta_y" type="revolute"><parent link="platform_tilt_carrier"/><child link="platform"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.002" upper="0.002" effort="100" velocity="0.1"/></joint>
  <!-- actuation line a: azimuth 180 deg -->
  <link name="beam_outer_a">
    <inertial><origin xyz="-0.012 0 0"/><mass value="0.012"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="-0.004 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="beam_inner_a">
    <!-- moving half of the APA (10 g) with the inner union and beam segment (5 g) -->
    <inertial><origin xyz="-0.015 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.044 0.012 0.016"/></geometry><material name="piezo"/></visual>
    <visual><origin xyz="-0.026 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="lever_a">
    <inertial><origin xyz="-0.0133 0 -0.0267"/><mass value="0.025"/><inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="4e-06"/></inertial>
    <visual><origin xyz="0 0 -0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry><material name="aluminium"/></visual>
    <visual><origin xyz="-0.02 0 -0.04"/><geometry><box size="0.04 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="pillar_a">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.008"/><inertia ixx="1.1e-06" ixy="0" ixz="0" iyy="1.1e-06" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.008 0.008 0.04"/></geometry><material name="aluminium"/></visual>
  </link>
  <joint name="flexure_1_a" type="revolute"><parent link="base"/><child link="beam_outer_a"/><origin xyz="-0.22 0 0.01" rpy="0 0 3.141592653589793"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="apa_a" type="prismatic"><parent link="beam_outer_a"/><child link="beam_inner_a"/><origin xyz="-0.03 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.41e-05" upper="0.0001059" effort="187" velocity="0.1"/></joint>
  <joint name="flexure_3_a" type="revolute"><parent link="base"/><child link="lever_a"/><origin xyz="-0.16 0 0.05" rpy="0 0 3.141592653589793"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="flexure_4_a" type="revolute"><parent link="lever_a"/><child link="pillar_a"/><origin xyz="-0.04 0 -0.04"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <flexstage:loop_joint name="flexure_2_a" type="revolute" parent="beam_inner_a" child="lever_a"><origin xyz="-0.03 0 0"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:loop_joint name="flexure_5_a" type="universal" parent="pillar_a" child="platform"><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:flexure joint="flexure_1_a" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="268.4" k_t="5386.9" k_a="17000000" k_s="17000000"/>
  <flexstage:flexure joint="flexure_2_a" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="272.7" k_t="13239.9" k_a="18000000" k_s="18000000"/>
  <flexstage:flexure joint="flexure_3_a" kind="lumped_hinge" material="AA7075-T651" k_b="209.4" k_b2="1251.4" k_t="32991.6" k_a="100000000" k_s="100000000"/>
  <flexstage:flexure joint="flexure_4_a" kind="lumped_hinge" material="AA7075-T651" k_b="110.7" k_b2="46032" k_t="1277" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="flexure_5_a" kind="lumped_hinge" material="AA7075-T651" k_b="105.8" k_b2="113.7" k_t="472.6" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="apa_a" kind="apa_mount" material="AA7075-T651" length="0.044" k_lateral="2e6" k_bend="500" k_torsion="500"/>
  <!-- actuation line b: azimuth 60 deg -->
  <link name="beam_outer_b">
    <inertial><origin xyz="-0.012 0 0"/><mass value="0.012"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="-0.004 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="beam_inner_b">
    <!-- moving half of the APA (10 g) with the inner union and beam segment (5 g) -->
    <inertial><origin xyz="-0.015 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.044 0.012 0.016"/></geometry><material name="piezo"/></visual>
    <visual><origin xyz="-0.026 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="lever_b">
    <inertial><origin xyz="-0.0133 0 -0.0267"/><mass value="0.025"/><inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="4e-06"/></inertial>
    <visual><origin xyz="0 0 -0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry><material name="aluminium"/></visual>
    <visual><origin xyz="-0.02 0 -0.04"/><geometry><box size="0.04 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="pillar_b">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.008"/><inertia ixx="1.1e-06" ixy="0" ixz="0" iyy="1.1e-06" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.008 0.008 0.04"/></geometry><material name="aluminium"/></visual>
  </link>
  <joint name="flexure_1_b" type="revolute"><parent link="base"/><child link="beam_outer_b"/><origin xyz="0.11 0.190525588832577 0.01" rpy="0 0 1.0471975511965976"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="apa_b" type="prismatic"><parent link="beam_outer_b"/><child link="beam_inner_b"/><origin xyz="-0.03 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.41e-05" upper="0.0001059" effort="187" velocity="0.1"/></joint>
  <joint name="flexure_3_b" type="revolute"><parent link="base"/><child link="lever_b"/><origin xyz="0.08 0.13856406460551 0.05" rpy="0 0 1.0471975511965976"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="flexure_4_b" type="revolute"><parent link="lever_b"/><child link="pillar_b"/><origin xyz="-0.04 0 -0.04"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <flexstage:loop_joint name="flexure_2_b" type="revolute" parent="beam_inner_b" child="lever_b"><origin xyz="-0.03 0 0"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:loop_joint name="flexure_5_b" type="universal" parent="pillar_b" child="platform"><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:flexure joint="flexure_1_b" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="268.4" k_t="5386.9" k_a="17000000" k_s="17000000"/>
  <flexstage:flexure joint="flexure_2_b" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="272.7" k_t="13239.9" k_a="18000000" k_s="18000000"/>
  <flexstage:flexure joint="flexure_3_b" kind="lumped_hinge" material="AA7075-T651" k_b="209.4" k_b2="1251.4" k_t="32991.6" k_a="100000000" k_s="100000000"/>
  <flexstage:flexure joint="flexure_4_b" kind="lumped_hinge" material="AA7075-T651" k_b="110.7" k_b2="46032" k_t="1277" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="flexure_5_b" kind="lumped_hinge" material="AA7075-T651" k_b="105.8" k_b2="113.7" k_t="472.6" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="apa_b" kind="apa_mount" material="AA7075-T651" length="0.044" k_lateral="2e6" k_bend="500" k_torsion="500"/>
  <!-- actuation line c: azimuth -60 deg -->
  <link name="beam_outer_c">
    <inertial><origin xyz="-0.012 0 0"/><mass value="0.012"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="-0.004 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="beam_inner_c">
    <!-- moving half of the APA (10 g) with the inner union and beam segment (5 g) -->
    <inertial><origin xyz="-0.015 0 0"/><mass value="0.015"/><inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.044 0.012 0.016"/></geometry><material name="piezo"/></visual>
    <visual><origin xyz="-0.026 0 0"/><geometry><box size="0.008 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="lever_c">
    <inertial><origin xyz="-0.0133 0 -0.0267"/><mass value="0.025"/><inertia ixx="4e-06" ixy="0" ixz="0" iyy="4e-06" iyz="0" izz="4e-06"/></inertial>
    <visual><origin xyz="0 0 -0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry><material name="aluminium"/></visual>
    <visual><origin xyz="-0.02 0 -0.04"/><geometry><box size="0.04 0.01 0.01"/></geometry><material name="aluminium"/></visual>
  </link>
  <link name="pillar_c">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.008"/><inertia ixx="1.1e-06" ixy="0" ixz="0" iyy="1.1e-06" iyz="0" izz="1e-07"/></inertial>
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.008 0.008 0.04"/></geometry><material name="aluminium"/></visual>
  </link>
  <joint name="flexure_1_c" type="revolute"><parent link="base"/><child link="beam_outer_c"/><origin xyz="0.11 -0.190525588832577 0.01" rpy="0 0 -1.0471975511965976"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="apa_c" type="prismatic"><parent link="beam_outer_c"/><child link="beam_inner_c"/><origin xyz="-0.03 0 0"/><axis xyz="-1 0 0"/><limit lower="-1.41e-05" upper="0.0001059" effort="187" velocity="0.1"/></joint>
  <joint name="flexure_3_c" type="revolute"><parent link="base"/><child link="lever_c"/><origin xyz="0.08 -0.13856406460551 0.05" rpy="0 0 -1.0471975511965976"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <joint name="flexure_4_c" type="revolute"><parent link="lever_c"/><child link="pillar_c"/><origin xyz="-0.04 0 -0.04"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.005" effort="10" velocity="1"/></joint>
  <flexstage:loop_joint name="flexure_2_c" type="revolute" parent="beam_inner_c" child="lever_c"><origin xyz="-0.03 0 0"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:loop_joint name="flexure_5_c" type="universal" parent="pillar_c" child="platform"><origin xyz="0 0 0.04"/><axis xyz="0 1 0"/></flexstage:loop_joint>
  <flexstage:flexure joint="flexure_1_c" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="268.4" k_t="5386.9" k_a="17000000" k_s="17000000"/>
  <flexstage:flexure joint="flexure_2_c" kind="lumped_hinge" material="AA7075-T651" k_b="104.7" k_b2="272.7" k_t="13239.9" k_a="18000000" k_s="18000000"/>
  <flexstage:flexure joint="flexure_3_c" kind="lumped_hinge" material="AA7075-T651" k_b="209.4" k_b2="1251.4" k_t="32991.6" k_a="100000000" k_s="100000000"/>
  <flexstage:flexure joint="flexure_4_c" kind="lumped_hinge" material="AA7075-T651" k_b="110.7" k_b2="46032" k_t="1277" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="flexure_5_c" kind="lumped_hinge" material="AA7075-T651" k_b="105.8" k_b2="113.7" k_t="472.6" k_a="25000000" k_s="25000000"/>
  <flexstage:flexure joint="apa_c" kind="apa_mount" material="AA7075-T651" length="0.044" k_lateral="2e6" k_bend="500" k_torsion="500"/>
</robot>
