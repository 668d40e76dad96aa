<?xml version="1.0"?>
<!-- UR5 (CB3), Universal Robots. Expanded by hand from ros-industrial/universal_robot (commit a7a2c54):
     ur_description/urdf/inc/ur_macro.xacro and ur_common.xacro with ur_description/config/ur5/
     default_kinematics.yaml (joint origins), joint_limits.yaml (limits: UR5 User Manual v3.13 and UR's
     "Max. joint torques" article) and physical_parameters.yaml (masses; inertias as solid cylinders,
     ur_common.xacro's cylinder_inertial, with the last of the duplicated wrist entries as a YAML reader
     takes them). Visual and collision geometry left out (meshes are not needed). URDF carries no
     armature: models/ur5_overlay.toml adds it. -->
<robot name="ur5">
  <link name="base_link"></link>
  <link name="base_link_inertia"><inertial><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><mass value="4.0"/><inertia ixx="0.00443333156" ixy="0.0" ixz="0.0" iyy="0.00443333156" iyz="0.0" izz="0.0072"/></inertial></link>
  <joint name="base_link-base_link_inertia" type="fixed"><parent link="base_link"/><child link="base_link_inertia"/><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141592653589793"/></joint>
  <joint name="shoulder_pan_joint" type="revolute"><parent link="base_link_inertia"/><child link="shoulder_link"/><origin xyz="0.0 0.0 0.089159" rpy="0.0 0.0 0.0"/><axis xyz="0.0 0.0 1.0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="shoulder_link"><inertial><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><mass value="3.7"/><inertia ixx="0.014972352344389999" ixy="0.0" ixz="0.0" iyy="0.014972352344389999" iyz="0.0" izz="0.01040625"/></inertial></link>
  <joint name="shoulder_lift_joint" type="revolute"><parent link="shoulder_link"/><child link="upper_arm_link"/><origin xyz="0.0 0.0 0.0" rpy="1.570796327 0.0 0.0"/><axis xyz="0.0 0.0 1.0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="upper_arm_link"><inertial><origin xyz="-0.2125 0.0 0.136" rpy="0.0 1.5707963267948966 0.0"/><mass value="8.393"/><inertia ixx="0.1338857818623325" ixy="0.0" ixz="0.0" iyy="0.1338857818623325" iyz="0.0" izz="0.0151074"/></inertial></link>
  <joint name="elbow_joint" type="revolute"><parent link="upper_arm_link"/><child link="forearm_link"/><origin xyz="-0.425 0.0 0.0" rpy="0.0 0.0 0.0"/><axis xyz="0.0 0.0 1.0"/><limit lower="-3.141592653589793" upper="3.141592653589793" effort="150.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="forearm_link"><inertial><origin xyz="-0.196125 0.0 0.0165" rpy="0.0 1.5707963267948966 0.0"/><mass value="2.275"/><inertia ixx="0.03121679102890359" ixy="0.0" ixz="0.0" iyy="0.03121679102890359" iyz="0.0" izz="0.004095"/></inertial></link>
  <joint name="wrist_1_joint" type="revolute"><parent link="forearm_link"/><child link="wrist_1_link"/><origin xyz="-0.39225 0.0 0.10915" rpy="0.0 0.0 0.0"/><axis xyz="0.0 0.0 1.0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="wrist_1_link"><inertial><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><mass value="1.219"/><inertia ixx="0.0020138887777775" ixy="0.0" ixz="0.0" iyy="0.0020138887777775" iyz="0.0" izz="0.0021942"/></inertial></link>
  <joint name="wrist_2_joint" type="revolute"><parent link="wrist_1_link"/><child link="wrist_2_link"/><origin xyz="0.0 -0.09465 -1.941303950897609e-11" rpy="1.570796327 0.0 0.0"/><axis xyz="0.0 0.0 1.0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="wrist_2_link"><inertial><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/><mass value="1.219"/><inertia ixx="0.0018310388509175" ixy="0.0" ixz="0.0" iyy="0.0018310388509175" iyz="0.0" izz="0.0021942"/></inertial></link>
  <joint name="wrist_3_joint" type="revolute"><parent link="wrist_2_link"/><child link="wrist_3_link"/><origin xyz="0.0 0.0823 -1.688001216681175e-11" rpy="1.570796326589793 3.141592653589793 3.141592653589793"/><axis xyz="0.0 0.0 1.0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/><dynamics damping="0" friction="0"/></joint>
  <link name="wrist_3_link"><inertial><origin xyz="0.0 0.0 -0.01525" rpy="0.0 0.0 0.0"/><mass value="0.1879"/><inertia ixx="8.062472608343e-05" ixy="0.0" ixz="0.0" iyy="8.062472608343e-05" iyz="0.0" izz="0.0001321171875"/></inertial></link>
  <link name="base"></link>
  <joint name="base_link-base_fixed_joint" type="fixed"><parent link="base_link"/><child link="base"/><origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 3.141592653589793"/></joint>
  <link name="flange"></link>
  <joint name="wrist_3-flange" type="fixed"><parent link="wrist_3_link"/><child link="flange"/><origin xyz="0.0 0.0 0.0" rpy="0.0 -1.5707963267948966 -1.5707963267948966"/></joint>
  <link name="tool0"></link>
  <joint name="flange-tool0" type="fixed"><parent link="flange"/><child link="tool0"/><origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 1.5707963267948966"/></joint>
</robot>
