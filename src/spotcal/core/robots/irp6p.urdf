<?xml version="1.0"?>
<!-- IRp-6 on pedestal (6 DOF), kinematics only (no meshes, nominal masses).
     Link lengths, joint axes and limits restate MRROC++ (ptroja/mrrocpp,
     src/robot/irp6p_m/kinematic_model_irp6p_with_wrist.cc) as given in shared/thesis/IRP6-KINEMATICS.md:
     a2 = 0.455 m lower arm, a3 = 0.67 m upper arm, d5 = 0.19 m wrist to flange,
     tool frame 0.25 m along the flange z axis (centre of the gripper jaws).
     The base frame has its origin on the shoulder axis, as in the closed form.
     Joint coupling: the controller's q2 is relative to the lower arm plus pi/2
     (joint3 origin pitch), q3 relative to the upper arm; the fixed rotation at
     joint6 makes q = 0 match the closed form's n, o, a.
     Masses are placeholders: only kinematics is used. -->
<robot name="irp6p">
  <link name="base"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="column_link"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="column" type="revolute">
    <parent link="base"/><child link="column_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="100" velocity="1"/>
  </joint>
  <link name="lower_arm_link"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="lower_arm" type="revolute">
    <parent link="column_link"/><child link="lower_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.268928" upper="-0.872665" effort="100" velocity="1"/>
  </joint>
  <link name="upper_arm_link"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="upper_arm" type="revolute">
    <parent link="lower_arm_link"/><child link="upper_arm_link"/>
    <origin xyz="0.455 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.610865" upper="0.698132" effort="100" velocity="1"/>
  </joint>
  <link name="wrist_link"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_pitch" type="revolute">
    <parent link="upper_arm_link"/><child link="wrist_link"/>
    <origin xyz="0.67 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.570796" upper="1.605703" effort="100" velocity="1"/>
  </joint>
  <link name="wrist_v_link"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_v" type="revolute">
    <parent link="wrist_link"/><child link="wrist_v_link"/>
    <origin xyz="0.19 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-10.000000" upper="10.000000" effort="100" velocity="1"/>
  </joint>
  <link name="flange"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="wrist_n" type="revolute">
    <parent link="wrist_v_link"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.880000" upper="2.930000" effort="100" velocity="1"/>
  </joint>
  <link name="effector"><inertial><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tool" type="fixed">
    <parent link="flange"/><child link="effector"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>
</robot>
