<!-- Kinova Gen3 (7 DOF), from MuJoCo Menagerie (google-deepmind/mujoco_menagerie, commit 39664247032,
     kinova_gen3/gen3.xml; BSD-3-Clause, Copyright (c) 2018, Kinova inc., see models/README.md),
     itself converted from Kinova's ros_kortex gen3.xacro. Kept as published: every body's frame,
     inertial, joint and range (joints 1, 3, 5 and 7 turn without limits). Changed for dyra and MuJoCo
     2.2.2: the meshes, geoms, camera, actuators and keyframes left out (dyra reads no geometry, and its
     inner loop is the actuator); <option integrator="implicitfast"/> left out (MuJoCo 2.3.3+);
     limited="true" written on the three ranges (2.2.2 has no autolimits default); armature="0.1" added
     to every joint (the file has none; Kinova publishes no rotor inertias; Menagerie's value for the
     UR5e's and the Panda's joints, an assumption). -->
<mujoco model="gen3">
  <compiler angle="radian"/>
  <default>
    <joint armature="0.1"/>
  </default>
  <worldbody>
    <body name="base_link">
      <inertial pos="-0.000648 -0.000166 0.084487" quat="0.999294 0.00139618 -0.0118387 0.035636" mass="1.697"
        diaginertia="0.00462407 0.00449437 0.00207755"/>
      <body name="shoulder_link" pos="0 0 0.15643" quat="0 1 0 0">
        <inertial pos="-2.3e-05 -0.010364 -0.07336" quat="0.707051 0.0451246 -0.0453544 0.704263" mass="1.3773"
          diaginertia="0.00488868 0.00457 0.00135132"/>
        <joint name="joint_1"/>
        <body name="half_arm_1_link" pos="0 0.005375 -0.12838" quat="1 1 0 0">
          <inertial pos="-4.4e-05 -0.09958 -0.013278" quat="0.482348 0.516286 -0.516862 0.483366" mass="1.1636"
            diaginertia="0.0113017 0.011088 0.00102532"/>
          <joint name="joint_2" limited="true" range="-2.24 2.24"/>
          <body name="half_arm_2_link" pos="0 -0.21038 -0.006375" quat="1 -1 0 0">
            <inertial pos="-4.4e-05 -0.006641 -0.117892" quat="0.706144 0.0213722 -0.0209128 0.707437" mass="1.1636"
              diaginertia="0.0111633 0.010932 0.00100671"/>
            <joint name="joint_3"/>
            <body name="forearm_link" pos="0 0.006375 -0.21038" quat="1 1 0 0">
              <inertial pos="-1.8e-05 -0.075478 -0.015006" quat="0.483678 0.515961 -0.515859 0.483455" mass="0.9302"
                diaginertia="0.00834839 0.008147 0.000598606"/>
              <joint name="joint_4" limited="true" range="-2.57 2.57"/>
              <body name="spherical_wrist_1_link" pos="0 -0.20843 -0.006375" quat="1 -1 0 0">
                <inertial pos="1e-06 -0.009432 -0.063883" quat="0.703558 0.0707492 -0.0707492 0.703558" mass="0.6781"
                  diaginertia="0.00165901 0.001596 0.000346988"/>
                <joint name="joint_5"/>
                <body name="spherical_wrist_2_link" pos="0 0.00017505 -0.10593" quat="1 1 0 0">
                  <inertial pos="1e-06 -0.045483 -0.00965" quat="0.44426 0.550121 -0.550121 0.44426" mass="0.6781"
                    diaginertia="0.00170087 0.001641 0.00035013"/>
                  <joint name="joint_6" limited="true" range="-2.09 2.09"/>
                  <body name="bracelet_link" pos="0 -0.10593 -0.00017505" quat="1 -1 0 0">
                    <inertial pos="0.000281 0.011402 -0.029798" quat="0.394358 0.596779 -0.577293 0.393789" mass="0.5"
                      diaginertia="0.000657336 0.000587019 0.000320645"/>
                    <joint name="joint_7"/>
                    <site name="pinch_site" pos="0 0 -0.061525" quat="0 1 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
