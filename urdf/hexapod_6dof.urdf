<?xml version="1.0"?>
<!-- Paper 002 (Portman, Sandler & Zahavi 2001): rigid 6-DOF parallel platform with welded (elastic)
     leg joints and hydraulic microactuator legs. Stage id hexapod_6dof. SI units.
     Base frame = the paper's X, Y, Z of Fig. 2 / Tables 1-2; the platform frame coincides with it at rest.
     Tree: base -> leg i: base weld (3 revolutes _rx _ry _rz, one elastic welded joint) -> cylinder
           -> actuator (prismatic along the leg, the hydraulic elongation 0-40 um) -> rod -> top weld.
     Leg 1 carries the platform in the tree (its top weld as 3 revolutes + fixed mount); legs 2-6 close
     their loops at the platform with flexstage:loop_joint (type spherical: the weld's three rotations),
     located at (0 0 L_i) in the rod frame = N_i in the base frame.
     Leg ends: Table 1 with y_M2 = 124 mm (printed 214 is a misprint: docs/papers.md 3(d) check 1).
     Probes 1-6 (Table 2) as sensor frames on the base: origin = contact point, x axis = measuring direction.
     Welds: stiffness [S]; bending_stiffness calibrated [C] so that the welded-leg model gives the
     paper's FE influence factor a = k12 = -0.02688 (docs/hexapod_6dof.md). -->
<robot name="hexapod_6dof" xmlns:flexstage="https://flexstage.dev/urdf">
  <!-- Leg steel: E = 2.1e5 MPa as in paper Eq. 1. -->
  <flexstage:material name="steel_S355" youngs_modulus="2.1e11" poisson_ratio="0.3" density="7850" yield_strength="3.55e8"/>
  <link name="base">
    <visual><origin xyz="0 0 -0.095"/><geometry><cylinder radius="0.24" length="0.03"/></geometry></visual>
  </link>
  <!-- Platform: steel plate about 340 mm across; m = 15 kg [S] (docs/papers.md 3(g)). -->
  <link name="platform">
    <inertial><origin xyz="0 0 0.04"/><mass value="15"/><inertia ixx="0.11" ixy="0" ixz="0" iyy="0.11" iyz="0" izz="0.2"/></inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.17" length="0.03"/></geometry></visual>
  </link>
  <!-- Leg 1: M1 = (167, 124, -80) mm, N1 = (32, 160, 25) mm, L = 174.774140 mm. -->
  <link name="leg1_base_weld_x"/>
  <link name="leg1_base_weld_y"/>
  <link name="leg1_cylinder"/>
  <link name="leg1_rod"><visual><origin xyz="0 0 0.0873870699818"/><geometry><cylinder radius="0.0175" length="0.174774139964"/></geometry></visual></link>
  <joint name="leg1_base_weld_rx" type="revolute"><parent link="base"/><child link="leg1_base_weld_x"/><origin xyz="0.167 0.124 -0.08" rpy="0 0.92632564283 2.88099026184"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg1_base_weld_ry" type="revolute"><parent link="leg1_base_weld_x"/><child link="leg1_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg1_base_weld_rz" type="revolute"><parent link="leg1_base_weld_y"/><child link="leg1_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg1_actuator" type="prismatic"><parent link="leg1_cylinder"/><child link="leg1_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg1_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg1_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <link name="leg1_top_weld_x"/>
  <joint name="leg1_top_weld_rx" type="revolute"><parent link="leg1_rod"/><child link="leg1_top_weld_x"/><origin xyz="0 0 0.174774139964"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <link name="leg1_top_weld_y"/>
  <joint name="leg1_top_weld_ry" type="revolute"><parent link="leg1_top_weld_x"/><child link="leg1_top_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <link name="leg1_top_weld_z"/>
  <joint name="leg1_top_weld_rz" type="revolute"><parent link="leg1_top_weld_y"/><child link="leg1_top_weld_z"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <!-- The platform frame is the base frame at rest: the inverse of leg 1's pose at N1. -->
  <joint name="platform_mount" type="fixed"><parent link="leg1_top_weld_z"/><child link="platform"/><origin xyz="0.0137935519225 0.162842795154 -0.0232585896337" rpy="0.330297354829 0.882651361649 -2.72384742222"/></joint>
  <flexstage:flexure joint="leg1_top_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Leg 2: M2 = (-167, 124, -80) mm, N2 = (-32, 160, 25) mm, L = 174.774140 mm. -->
  <link name="leg2_base_weld_x"/>
  <link name="leg2_base_weld_y"/>
  <link name="leg2_cylinder"/>
  <link name="leg2_rod"><visual><origin xyz="0 0 0.0873870699818"/><geometry><cylinder radius="0.0175" length="0.174774139964"/></geometry></visual></link>
  <joint name="leg2_base_weld_rx" type="revolute"><parent link="base"/><child link="leg2_base_weld_x"/><origin xyz="-0.167 0.124 -0.08" rpy="0 0.92632564283 0.260602391747"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg2_base_weld_ry" type="revolute"><parent link="leg2_base_weld_x"/><child link="leg2_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg2_base_weld_rz" type="revolute"><parent link="leg2_base_weld_y"/><child link="leg2_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg2_actuator" type="prismatic"><parent link="leg2_cylinder"/><child link="leg2_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg2_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg2_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <flexstage:loop_joint name="leg2_top_weld" type="spherical" parent="leg2_rod" child="platform"><origin xyz="0 0 0.174774139964"/></flexstage:loop_joint>
  <flexstage:flexure joint="leg2_top_weld" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Leg 3: M3 = (-191, 83, -80) mm, N3 = (-156.5, -52, 25) mm, L = 174.471344 mm. -->
  <link name="leg3_base_weld_x"/>
  <link name="leg3_base_weld_y"/>
  <link name="leg3_cylinder"/>
  <link name="leg3_rod"><visual><origin xyz="0 0 0.087235672176"/><geometry><cylinder radius="0.0175" length="0.174471344352"/></geometry></visual></link>
  <joint name="leg3_base_weld_rx" type="revolute"><parent link="base"/><child link="leg3_base_weld_x"/><origin xyz="-0.191 0.083 -0.08" rpy="0 0.925020743948 -1.32059577902"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg3_base_weld_ry" type="revolute"><parent link="leg3_base_weld_x"/><child link="leg3_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg3_base_weld_rz" type="revolute"><parent link="leg3_base_weld_y"/><child link="leg3_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg3_actuator" type="prismatic"><parent link="leg3_cylinder"/><child link="leg3_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg3_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg3_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <flexstage:loop_joint name="leg3_top_weld" type="spherical" parent="leg3_rod" child="platform"><origin xyz="0 0 0.174471344352"/></flexstage:loop_joint>
  <flexstage:flexure joint="leg3_top_weld" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Leg 4: M4 = (-24, -207.5, -80) mm, N4 = (-123.5, -108, 25) mm, L = 175.571923 mm. -->
  <link name="leg4_base_weld_x"/>
  <link name="leg4_base_weld_y"/>
  <link name="leg4_cylinder"/>
  <link name="leg4_rod"><visual><origin xyz="0 0 0.0877859612922"/><geometry><cylinder radius="0.0175" length="0.175571922584"/></geometry></visual></link>
  <joint name="leg4_base_weld_rx" type="revolute"><parent link="base"/><child link="leg4_base_weld_x"/><origin xyz="-0.024 -0.2075 -0.08" rpy="0 0.929736098599 2.35619449019"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg4_base_weld_ry" type="revolute"><parent link="leg4_base_weld_x"/><child link="leg4_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg4_base_weld_rz" type="revolute"><parent link="leg4_base_weld_y"/><child link="leg4_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg4_actuator" type="prismatic"><parent link="leg4_cylinder"/><child link="leg4_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg4_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg4_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <flexstage:loop_joint name="leg4_top_weld" type="spherical" parent="leg4_rod" child="platform"><origin xyz="0 0 0.175571922584"/></flexstage:loop_joint>
  <flexstage:flexure joint="leg4_top_weld" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Leg 5: M5 = (24, -207.5, -80) mm, N5 = (123.5, -108, 25) mm, L = 175.571923 mm. -->
  <link name="leg5_base_weld_x"/>
  <link name="leg5_base_weld_y"/>
  <link name="leg5_cylinder"/>
  <link name="leg5_rod"><visual><origin xyz="0 0 0.0877859612922"/><geometry><cylinder radius="0.0175" length="0.175571922584"/></geometry></visual></link>
  <joint name="leg5_base_weld_rx" type="revolute"><parent link="base"/><child link="leg5_base_weld_x"/><origin xyz="0.024 -0.2075 -0.08" rpy="0 0.929736098599 0.785398163397"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg5_base_weld_ry" type="revolute"><parent link="leg5_base_weld_x"/><child link="leg5_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg5_base_weld_rz" type="revolute"><parent link="leg5_base_weld_y"/><child link="leg5_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg5_actuator" type="prismatic"><parent link="leg5_cylinder"/><child link="leg5_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg5_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg5_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <flexstage:loop_joint name="leg5_top_weld" type="spherical" parent="leg5_rod" child="platform"><origin xyz="0 0 0.175571922584"/></flexstage:loop_joint>
  <flexstage:flexure joint="leg5_top_weld" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Leg 6: M6 = (191, 83, -80) mm, N6 = (156.5, -52, 25) mm, L = 174.471344 mm. -->
  <link name="leg6_base_weld_x"/>
  <link name="leg6_base_weld_y"/>
  <link name="leg6_cylinder"/>
  <link name="leg6_rod"><visual><origin xyz="0 0 0.087235672176"/><geometry><cylinder radius="0.0175" length="0.174471344352"/></geometry></visual></link>
  <joint name="leg6_base_weld_rx" type="revolute"><parent link="base"/><child link="leg6_base_weld_x"/><origin xyz="0.191 0.083 -0.08" rpy="0 0.925020743948 -1.82099687457"/><axis xyz="1 0 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/><dynamics damping="0" friction="0"/></joint>
  <joint name="leg6_base_weld_ry" type="revolute"><parent link="leg6_base_weld_x"/><child link="leg6_base_weld_y"/><axis xyz="0 1 0"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg6_base_weld_rz" type="revolute"><parent link="leg6_base_weld_y"/><child link="leg6_cylinder"/><axis xyz="0 0 1"/><limit lower="-0.001" upper="0.001" effort="1000" velocity="0.01"/></joint>
  <joint name="leg6_actuator" type="prismatic"><parent link="leg6_cylinder"/><child link="leg6_rod"/><axis xyz="0 0 1"/><limit lower="0" upper="4e-5" effort="80000" velocity="0.001"/></joint>
  <flexstage:flexure joint="leg6_base_weld_rx" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Eq. 1 cylinder: l_p = 70 mm, D_out = 35 mm, D_in = 30 mm (paper Sec. 2). -->
  <flexstage:flexure joint="leg6_actuator" kind="hydraulic_cylinder" material="steel_S355" length="0.07" outer_diameter="0.035" inner_diameter="0.03"/>
  <flexstage:loop_joint name="leg6_top_weld" type="spherical" parent="leg6_rod" child="platform"><origin xyz="0 0 0.174471344352"/></flexstage:loop_joint>
  <flexstage:flexure joint="leg6_top_weld" kind="welded_joint" material="steel_S355" axial_stiffness="2e10" shear_stiffness="1e10" bending_stiffness="485000" torsional_stiffness="373076.923077"/>
  <!-- Probes (Table 2; directions with the exact sqrt(3)/2 that matrix (29) used). -->
  <link name="probe1"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe1_mount" type="fixed"><parent link="base"/><child link="probe1"/><origin xyz="-0.047148 -0.080337 0.055" rpy="0 -0 -1.0471975512"/></joint>
  <link name="probe2"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe2_mount" type="fixed"><parent link="base"/><child link="probe2"/><origin xyz="0.063311 -0.039658 0.055" rpy="0 -0 -1.0471975512"/></joint>
  <link name="probe3"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe3_mount" type="fixed"><parent link="base"/><child link="probe3"/><origin xyz="0.05506 0.030634 0.055" rpy="0 -0 0.523598775598"/></joint>
  <link name="probe4"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe4_mount" type="fixed"><parent link="base"/><child link="probe4"/><origin xyz="0.122622 -0.072387 0.025" rpy="0 -1.57079632679 0"/></joint>
  <link name="probe5"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe5_mount" type="fixed"><parent link="base"/><child link="probe5"/><origin xyz="0.00122 0.143887 0.025" rpy="0 -1.57079632679 0"/></joint>
  <link name="probe6"><visual><geometry><sphere radius="0.004"/></geometry></visual></link>
  <joint name="probe6_mount" type="fixed"><parent link="base"/><child link="probe6"/><origin xyz="-0.125842 -0.068036 0.025" rpy="0 -1.57079632679 0"/></joint>
</robot>
