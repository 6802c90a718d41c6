<!-- A Sawyer-like arm over a table with a block, for sawyer-reach and
     sawyer-pick. Written for onedemo from primitive geoms.

     The arm: 7 revolute joints (base yaw j0; shoulder pitch j1 and upper-arm roll
     j2; elbow pitch j3 and forearm roll j4; wrist pitch j5 and hand roll j6;
     each pair shares a body and a pivot) with
     Sawyer's proportions (shoulder offset 0.081 m forward and 0.237 m up from
     the base joint, upper arm 0.4 m, forearm 0.4 m, wrist to palm 0.14 m).
     The bodies are laid out in the arm's ready pose, so qpos0 is that pose:
     robot facing +y, hand straight down over the table at (0, 0.6).

     As in the authors' Sawyer envs, the hand is driven by a mocap body: the
     weld below holds the hand to it, and the passive arm follows (its joints
     are damped; its links are light and do not collide). The env moves the
     mocap. The two fingers slide along the hand's x axis under position
     actuators (joint value 0 = open, 0.04 = closed).

     Contact groups: table and block collide (contype 1); the fingers collide
     with the block only (contype/conaffinity 2), so a finger may graze the
     table without pushing the hand off its target. -->
<mujoco model="sawyer">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" gravity="0 0 -9.81"/>
  <default>
    <joint damping="2" armature="0.05" limited="false"/>
    <geom contype="0" conaffinity="0" density="50"/>
    <default class="finger">
      <joint type="slide" damping="5" armature="0.1" limited="true" range="0 0.04"/>
      <geom type="box" size="0.005 0.012 0.0425" contype="2" conaffinity="2" density="1000" friction="1.5 0.01 0.001"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -0.8" size="3 3 0.1" contype="1" conaffinity="1"/>
    <geom name="table" type="box" pos="0 0.6 -0.02" size="0.6 0.4 0.02" contype="1" conaffinity="1"/>
    <geom name="pedestal" type="cylinder" fromto="0 0 -0.8 0 0 0.08" size="0.08"/>
    <body name="l0" pos="0 0 0.08">
      <joint name="j0" type="hinge" axis="0 0 1"/>
      <geom name="l0" type="capsule" fromto="0 0 0 0 0.081 0.237" size="0.06"/>
      <body name="l1" pos="0 0.081 0.237">
        <joint name="j1" type="hinge" axis="1 0 0"/>
        <joint name="j2" type="hinge" axis="0 0.4772 0.8788"/>
        <geom name="upper_arm" type="capsule" fromto="0 0 0 0 0.1909 0.3515" size="0.05"/>
        <body name="l3" pos="0 0.1909 0.3515">
          <joint name="j3" type="hinge" axis="1 0 0"/>
          <joint name="j4" type="hinge" axis="0 0.8206 -0.5715"/>
          <geom name="forearm" type="capsule" fromto="0 0 0 0 0.3281 -0.2285" size="0.04"/>
          <body name="hand" pos="0 0.3281 -0.2285">
            <joint name="j5" type="hinge" axis="1 0 0"/>
            <joint name="j6" type="hinge" axis="0 0 1"/>
            <geom name="wrist" type="capsule" fromto="0 0 0 0 0 -0.13" size="0.035"/>
            <geom name="palm" type="box" pos="0 0 -0.14" size="0.06 0.02 0.01" density="500"/>
            <site name="grip" pos="0 0 -0.215" size="0.005"/>
            <body name="rightfinger" pos="0 0 -0.15">
              <joint name="r_close" class="finger" axis="-1 0 0"/>
              <geom name="rightfinger" class="finger" pos="0.05 0 -0.0425"/>
            </body>
            <body name="leftfinger" pos="0 0 -0.15">
              <joint name="l_close" class="finger" axis="1 0 0"/>
              <geom name="leftfinger" class="finger" pos="-0.05 0 -0.0425"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="mocap" mocap="true" pos="0 0.6 0.44"/>
    <body name="block" pos="0 0.7 0.02">
      <freejoint name="block"/>
      <geom name="block" type="box" size="0.02 0.02 0.02" mass="0.1" contype="1" conaffinity="3" friction="1 0.005 0.0001"/>
    </body>
  </worldbody>
  <equality>
    <weld name="hand_to_mocap" body1="mocap" body2="hand" solref="0.02 1"/>
  </equality>
  <actuator>
    <position name="r_close" joint="r_close" kp="300" ctrllimited="true" ctrlrange="0 0.04"/>
    <position name="l_close" joint="l_close" kp="300" ctrllimited="true" ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
