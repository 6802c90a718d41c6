<!-- The cylinder task's arena on MuJoCo, with the same physics as the rapier
     backend (crates/onedemo-envs/src/cylinder.rs): the point arena of
     assets/mjcf/point/point.xml (1 kg pusher ball of radius 0.02 m, viscous
     damping 0.1 N·s/m, 10·a N per axis, walls bounding [-1, 1]², no gravity,
     4 Euler steps of 0.0025 s per 0.01 s env step) plus an upright cylinder
     of radius 0.05 m and 0.5 kg on two slide joints, its floor friction
     modelled as viscous damping 5 1/s × 0.5 kg = 2.5 N·s/m (rapier's linear
     damping of 5 1/s). Contacts are frictionless (condim 1) and strongly
     overdamped soft contacts (solref 0.01 10): inelastic, as rapier's
     restitution-free contacts. Written for onedemo. -->
<mujoco model="cylinder-arena">
  <compiler angle="radian"/>
  <option timestep="0.0025" integrator="Euler" gravity="0 0 0"/>
  <default>
    <geom friction="0 0 0" condim="1" solref="0.01 10" contype="1" conaffinity="1"/>
  </default>
  <worldbody>
    <geom name="wall_px" type="box" pos="1.5 0 0" size="0.5 2 0.5"/>
    <geom name="wall_nx" type="box" pos="-1.5 0 0" size="0.5 2 0.5"/>
    <geom name="wall_py" type="box" pos="0 1.5 0" size="2 0.5 0.5"/>
    <geom name="wall_ny" type="box" pos="0 -1.5 0" size="2 0.5 0.5"/>
    <body name="agent" pos="0 0 0">
      <joint name="agent_x" type="slide" axis="1 0 0" damping="0.1"/>
      <joint name="agent_y" type="slide" axis="0 1 0" damping="0.1"/>
      <geom name="agent" type="sphere" size="0.02" mass="1"/>
    </body>
    <body name="cylinder" pos="0 0 0">
      <joint name="cylinder_x" type="slide" axis="1 0 0" damping="2.5"/>
      <joint name="cylinder_y" type="slide" axis="0 1 0" damping="2.5"/>
      <geom name="cylinder" type="cylinder" size="0.05 0.05" mass="0.5"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="force_x" joint="agent_x" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="force_y" joint="agent_y" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
