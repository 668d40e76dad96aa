<!-- KUKA LBR iiwa 14, from MuJoCo Menagerie (google-deepmind/mujoco_menagerie, commit 28ffb48b5c1d,
     kuka_iiwa_14/iiwa14.xml; BSD-3-Clause, see models/README.md), itself derived from the Drake
     developers' iiwa14_spheres_dense_collision.urdf. Kept as published: every body's frame, inertial,
     joint axis and range. Changed for dyra and MuJoCo 2.2.2: the meshes, geoms, materials, light,
     actuators and keyframe left out (dyra reads no geometry, and its inner loop is the actuator);
     <option integrator="implicitfast"/> left out (MuJoCo 2.3.3+; 2.2.2 rejects the keyword);
     armature="0.1" added to every joint (the file has none; KUKA publishes no rotor inertias; 0.1 kg m^2
     is Menagerie's value for the UR5e's and the Panda's joints, an assumption, as for models/ur5 and
     models/panda). -->
<mujoco model="iiwa14">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="iiwa">
      <joint axis="0 0 1" armature="0.1"/>
      <default class="joint1">
        <joint range="-2.96706 2.96706"/>
        <default class="joint2">
          <joint range="-2.0944 2.0944"/>
        </default>
      </default>
      <default class="joint3">
        <joint range="-3.05433 3.05433"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="base" childclass="iiwa">
      <inertial mass="5" pos="-0.1 0 0.07" diaginertia="0.05 0.06 0.03"/>
      <body name="link1" pos="0 0 0.1575">
        <inertial mass="5.76" pos="0 -0.03 0.12" diaginertia="0.0333 0.033 0.0123"/>
        <joint name="joint1" class="joint1"/>
        <body name="link2" pos="0 0 0.2025" quat="0 0 1 1">
          <inertial mass="6.35" pos="0.0003 0.059 0.042" diaginertia="0.0305 0.0304 0.011"/>
          <joint name="joint2" class="joint2"/>
          <body name="link3" pos="0 0.2045 0" quat="0 0 1 1">
            <inertial mass="3.5" pos="0 0.03 0.13" diaginertia="0.025 0.0238 0.0076"/>
            <joint name="joint3" class="joint1"/>
            <body name="link4" pos="0 0 0.2155" quat="1 1 0 0">
              <inertial mass="3.5" pos="0 0.067 0.034" diaginertia="0.017 0.0164 0.006"/>
              <joint name="joint4" class="joint2"/>
              <body name="link5" pos="0 0.1845 0" quat="0 0 1 1">
                <inertial mass="3.5" pos="0.0001 0.021 0.076" diaginertia="0.01 0.0087 0.00449"/>
                <joint name="joint5" class="joint1"/>
                <body name="link6" pos="0 0 0.2155" quat="1 1 0 0">
                  <inertial mass="1.8" pos="0 0.0006 0.0004" diaginertia="0.0049 0.0047 0.0036"/>
                  <joint name="joint6" class="joint2"/>
                  <body name="link7" pos="0 0.081 0" quat="0 0 1 1">
                    <inertial mass="1.2" pos="0 0 0.02" diaginertia="0.001 0.001 0.001"/>
                    <joint name="joint7" class="joint3"/>
                    <site pos="0 0 0.045" name="attachment_site"/>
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
