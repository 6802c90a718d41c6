<!-- Reacher: a two-link planar arm reaching for a target, with the geometry and
     dynamics of Gymnasium's Reacher-v2 (links 0.1 m and 0.11 m to the fingertip,
     joint armature 1 and damping 1, motors of gear 200 with ctrlrange ±1,
     timestep 0.01 s RK4; the env takes 2 steps per action). The target is a
     body on two slide joints, placed at reset. Written for onedemo. -->
<mujoco model="reacher">
  <compiler angle="radian" inertiafromgeom="true"/>
  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom contype="0" conaffinity="0" friction="1 0.1 0.1"/>
  </default>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="0.01"/>
  <worldbody>
    <geom name="ground" type="plane" pos="0 0 0" size="1 1 10"/>
    <geom name="root" type="cylinder" fromto="0 0 0 0 0 0.02" size="0.011"/>
    <body name="body0" pos="0 0 0.01">
      <joint name="joint0" type="hinge" axis="0 0 1" pos="0 0 0" limited="false"/>
      <geom name="link0" type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>
      <body name="body1" pos="0.1 0 0">
        <joint name="joint1" type="hinge" axis="0 0 1" pos="0 0 0" range="-3.0 3.0"/>
        <geom name="link1" type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>
        <body name="fingertip" pos="0.11 0 0">
          <geom name="fingertip" type="sphere" pos="0 0 0" size="0.01"/>
        </body>
      </body>
    </body>
    <body name="target" pos="0 0 0.01">
      <joint name="target_x" type="slide" axis="1 0 0" armature="0" damping="0" range="-0.27 0.27"/>
      <joint name="target_y" type="slide" axis="0 1 0" armature="0" damping="0" range="-0.27 0.27"/>
      <geom name="target" type="sphere" pos="0 0 0" size="0.009"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="joint0" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="elbow" joint="joint1" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
