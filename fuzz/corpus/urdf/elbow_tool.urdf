<?xml version="1.0"?>
<robot name="elbow_urdf">
  <link name="base"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <dynamics damping="3.0" friction="0.0"/>
  </joint>
  <link name="upper_arm">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0833" iyz="0" izz="0.0833"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
    <dynamics damping="3.0" friction="0.0"/>
  </joint>
  <link name="forearm">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0833" iyz="0" izz="0.0833"/></inertial>
  </link>
  <joint name="tool_mount" type="fixed"><parent link="forearm"/><child link="tool"/><origin xyz="1 0 0" rpy="0 0 0"/></joint>
  <link name="tool"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
</robot>