<!-- Hopper: a planar one-legged robot (torso, thigh, leg, foot) with the
     geometry, masses, joint ranges and contact settings of Gymnasium's
     Hopper-v3 hopper.xml, written for onedemo in local coordinates (capsules
     as fromto segments relative to their body; every joint at its body's
     origin except the root slides, whose position does not affect dynamics).
     Global coordinates, for checking: torso capsule z 1.45 to 1.05, thigh
     1.05 to 0.6, leg 0.6 to 0.1, foot x -0.13 to 0.26 at z 0.1.
     Densities are MuJoCo's default (1000), so masses follow from the geoms.
     Rendering assets (textures, materials, lights, camera) are left out. -->
<mujoco model="hopper">
  <compiler angle="degree" inertiafromgeom="true"/>
  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom conaffinity="1" condim="1" contype="1" margin="0.001" solimp=".8 .8 .01" solref=".02 1"/>
  </default>
  <option integrator="RK4" timestep="0.002"/>
  <!-- Capacity only, not physics: MuJoCo 2.2's defaults (njmax 500, nconmax
       100) make a 3.2 MB mjData plus a 10 MB stack, and mj_resetData clears
       all of it, ~150 us per reset inside a run, where the explorer's falls
       end episodes every 10-50 steps. The hopper never needs more than 6
       contacts and 22 constraint rows (200 random episodes of 4 000 steps,
       lying on the floor included); 4x that fits, and overflowing would be
       MuJoCo's CNSTRFULL warning, which Sim::check turns into an error. -->
  <size njmax="100" nconmax="25"/>
  <worldbody>
    <geom name="floor" type="plane" conaffinity="1" condim="3" pos="0 0 0" size="20 20 .125"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25" armature="0" damping="0" stiffness="0" limited="false"/>
      <joint name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25" armature="0" damping="0" stiffness="0" limited="false"/>
      <joint name="rooty" type="hinge" axis="0 1 0" pos="0 0 0" armature="0" damping="0" stiffness="0" limited="false"/>
      <geom name="torso_geom" type="capsule" fromto="0 0 0.2 0 0 -0.2" size="0.05" friction="0.9"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
        <geom name="thigh_geom" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.05" friction="0.9"/>
        <body name="leg" pos="0 0 -0.45">
          <joint name="leg_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-150 0"/>
          <geom name="leg_geom" type="capsule" fromto="0 0 0 0 0 -0.5" size="0.04" friction="0.9"/>
          <body name="foot" pos="0 0 -0.5">
            <joint name="foot_joint" type="hinge" axis="0 -1 0" pos="0 0 0" range="-45 45"/>
            <geom name="foot_geom" type="capsule" fromto="-0.13 0 0 0.26 0 0" size="0.06" friction="2.0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thigh" joint="thigh_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="leg" joint="leg_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="foot" joint="foot_joint" gear="200" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
