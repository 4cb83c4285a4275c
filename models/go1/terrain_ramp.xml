<!--
  A ramp (quadctl terrain type ramp, docs/terrain-and-pushes.md): an inclined box whose top face
  rises from the floor at terrain.start over terrain.length (horizontal run) at
  terrain.ramp_angle, then a 3 m plateau at the top. quadctl sim sizes, tilts and places both at
  load; the values here are only what a viewer shows (10 deg over 1 m from x = 1 m).
-->
<mujoco model="go1_terrain_ramp">
  <include file="scene.xml"/>
  <worldbody>
    <geom name="terrain_ramp" type="box" size="0.5077 1 0.1" pos="1.5174 0 -0.0103"
          quat="0.9962 0 -0.0872 0" condim="3" friction="0.6 0.005 0.0001" rgba="0.65 0.55 0.45 1"/>
    <geom name="terrain_ramp_top" type="box" size="1.5 1 0.0882" pos="3.5 0 0.0882" condim="3"
          friction="0.6 0.005 0.0001" rgba="0.6 0.5 0.4 1"/>
  </worldbody>
</mujoco>
