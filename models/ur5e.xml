<!-- Universal Robots UR5e, from MuJoCo Menagerie (google-deepmind/mujoco_menagerie, commit 1b428b08bb26,
     universal_robots_ur5e/ur5e.xml; BSD-3-Clause, see models/README.md), itself from Universal Robots'
     ROS description. Kept as published: every body's frame, inertial, joint axis and range, and the
     joints' armature (0.1 kg m^2) and damping (200 N m s/rad on the size-3 joints, 15 on the size-1:
     Menagerie's, which steadies its position servos, "not carefully tuned" by Menagerie's own account;
     dyra reads it as the joints' viscous friction).
     Changed for dyra: the meshes, geoms, materials, light, actuators and keyframe left out (dyra reads
     no geometry, and its inner loop is the actuator). Loads in MuJoCo 2.2.2 as published once the
     mesh files are present. -->
<mujoco model="ur5e">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="-6.28319 6.28319"/>
    <default class="size3">
      <joint armature="0.1" damping="200"/>
      <default class="size3_limited">
        <joint range="-3.1415 3.1415"/>
      </default>
    </default>
    <default class="size1">
      <joint armature="0.1" damping="15"/>
    </default>
  </default>
  <worldbody>
    <body name="base" quat="1 0 0 1">
      <inertial mass="4.0" pos="0 0 0" diaginertia="0.00443333156 0.00443333156 0.0072"/>
      <body name="shoulder_link" pos="0 0 0.163">
        <inertial mass="3.7" pos="0 0 0" diaginertia="0.0102675 0.0102675 0.00666"/>
        <joint name="shoulder_pan_joint" class="size3" axis="0 0 1"/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="1 0 1 0">
          <inertial mass="8.393" pos="0 0 0.2125" diaginertia="0.133886 0.133886 0.0151074"/>
          <joint name="shoulder_lift_joint" class="size3"/>
          <body name="forearm_link" pos="0 -0.131 0.425">
            <inertial mass="2.275" pos="0 0 0.196" diaginertia="0.0311796 0.0311796 0.004095"/>
            <joint name="elbow_joint" class="size3_limited"/>
            <body name="wrist_1_link" pos="0 0 0.392" quat="1 0 1 0">
              <inertial mass="1.219" pos="0 0.127 0" diaginertia="0.0025599 0.0025599 0.0021942"/>
              <joint name="wrist_1_joint" class="size1"/>
              <body name="wrist_2_link" pos="0 0.127 0">
                <inertial mass="1.219" pos="0 0 0.1" diaginertia="0.0025599 0.0025599 0.0021942"/>
                <joint name="wrist_2_joint" axis="0 0 1" class="size1"/>
                <body name="wrist_3_link" pos="0 0 0.1">
                  <inertial mass="0.1889" pos="0 0.0771683 0" quat="1 0 0 1"
                      diaginertia="0.000132134 9.90863e-05 9.90863e-05"/>
                  <joint name="wrist_3_joint" class="size1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
