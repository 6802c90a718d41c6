<!-- The point-mass arena of point-chase and point-multi-goal on MuJoCo, with the
     same physics as the rapier backend (crates/onedemo-envs/src/point_mass.rs):
     a 1 kg ball of radius 0.02 m on two slide joints in the plane, viscous
     damping 0.1 N·s/m, pushed by 10·a N per axis (a ∈ [-1, 1]), inside walls
     bounding [-1, 1]², no gravity. One env step (0.01 s) is 4 Euler steps of
     0.0025 s with the force held: rapier's solver also takes 4 substeps per
     step, so free-flight paths agree (tests/tests/cross_backend.rs). Contacts
     are MuJoCo's soft contacts, strongly overdamped (solref 0.01 10) so that a
     wall stops the agent as rapier's rigid, restitution-free walls do (up to a
     few mm of penetration). Written for onedemo. -->
<mujoco model="point-arena">
  <compiler angle="radian"/>
  <option timestep="0.0025" integrator="Euler" gravity="0 0 0"/>
  <default>
    <geom friction="0 0 0" solref="0.01 10" contype="1" conaffinity="1"/>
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
  </worldbody>
  <actuator>
    <motor name="force_x" joint="agent_x" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="force_y" joint="agent_y" gear="10" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
