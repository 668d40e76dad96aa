<!-- An MJCF arm with what the reader must get right: a mount welded to the world at an angle,
     anchors off the body origin, reference positions, a body with two hinges, a welded plate in the
     chain, a slide joint, friction and armature, and two finger branches (a slide and a hinge) that
     must be frozen and merged. Not a real robot: every number is there to be read. -->
<mujoco model="features">
  <compiler angle="radian"/>
  <option gravity="0.3 -0.2 -9.7"/>
  <worldbody>
    <body name="mount" pos="0.1 0 0.2" quat="0.9 0.1 0.2 0.3">
      <inertial pos="0 0 0.05" mass="3" diaginertia="0.02 0.02 0.01"/>
      <body name="l1" pos="0 0 0.3">
        <inertial pos="0.01 0.02 0.1" quat="0.8 0.3 -0.2 0.1" mass="2.5" diaginertia="0.03 0.025 0.01"/>
        <joint name="j1" axis="0 0 1" pos="0.02 0.01 0" ref="0.4" limited="true" range="-2 2.5" armature="0.05"
          damping="0.3" frictionloss="0.1"/>
        <body name="l2" pos="0.3 0 0" euler="0.3 0.2 0.1">
          <inertial pos="0.15 0 0.01" mass="1.8" diaginertia="0.004 0.03 0.031"/>
          <joint name="j2a" axis="0 1 0" pos="0 0 0.05" armature="0.02"/>
          <joint name="j2b" axis="1 0.2 0" pos="0.01 0 0" ref="-0.3" limited="true" range="-1.5 1.5"/>
          <body name="plate" pos="0.25 0.02 0" quat="0.7 0 0.7 0.1">
            <inertial pos="0.01 0 0" mass="0.4" diaginertia="0.001 0.001 0.0015"/>
            <body name="l3" pos="0.1 0 0.02">
              <inertial pos="0 0.01 0.05" mass="0.9" diaginertia="0.003 0.002 0.001"/>
              <joint name="s3" type="slide" axis="0 0.3 1" limited="true" range="-0.1 0.2" ref="0.05" damping="2"/>
              <body name="l4" pos="0 0 0.12" quat="0.9 0.2 0 0.3">
                <inertial pos="0.03 0 0.02" quat="0.5 0.5 0.5 0.5" mass="0.6" diaginertia="0.0011 0.0009 0.0004"/>
                <joint name="j4" axis="0 1 0" armature="0.01"/>
                <body name="finger_a" pos="0.05 0.02 0">
                  <inertial pos="0.01 0 0" mass="0.1" diaginertia="1e-5 2e-5 2e-5"/>
                  <joint name="fa" type="slide" axis="1 0 0" limited="true" range="0 0.04"/>
                </body>
                <body name="finger_b" pos="0.05 -0.02 0">
                  <inertial pos="0.02 0 0" mass="0.15" diaginertia="1e-5 3e-5 3e-5"/>
                  <joint name="fb" axis="0 0 1" limited="true" range="-1 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
