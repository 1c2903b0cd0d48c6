<?xml version="1.0"?>
<!--
  The contract's test stage (docs/adding_a_stage.md): one carriage on one parallelogram of
  two fixed-guided BeCu leaf beams, k = beams*12*E*I/L^3 with I = w*t^3/12. With these
  numbers k = 2*12*130e9*(0.02*0.0005^3/12)/0.08^3 = 1269.5 N/m and, with the carriage's
  0.5 kg, f1 = sqrt(k/m)/(2 pi) = 8.02 Hz.
-->
<robot name="flexure_1dof" xmlns:flexstage="https://flexstage.dev/urdf">
  <link name="base"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>
  <joint name="carriage_slide" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.002" upper="0.002" effort="10.0" velocity="1.0"/>
  </joint>
  <flexstage:flexure joint="carriage_slide" kind="beam_parallelogram" material="BeCu-C17200"
      beams="2" length="0.080" width="0.020" thickness="0.0005"/>
</robot>
