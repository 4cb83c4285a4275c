<!--
  A step across the path (quadctl terrain type step, docs/terrain-and-pushes.md). quadctl sim
  sizes and places the box at load from the config's terrain section (start, length, width,
  step_height); the values here are only what a viewer shows (a 5 cm step 1 m ahead).
-->
<mujoco model="go1_terrain_step">
  <include file="scene.xml"/>
  <worldbody>
    <geom name="terrain_step" type="box" size="0.5 1 0.025" pos="1.5 0 0.025" condim="3"
          friction="0.6 0.005 0.0001" rgba="0.65 0.55 0.45 1"/>
  </worldbody>
</mujoco>
