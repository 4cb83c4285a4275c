<!--
  Random rough ground (quadctl terrain type rough, docs/terrain-and-pushes.md): a heightfield
  from terrain.start over terrain.length x terrain.width. quadctl sim writes its elevation at
  load from terrain.rough_seed (smooth random bumps every 0.1 m, 0 to terrain.rough_amplitude
  above the floor, faded to the floor at the edges); a viewer without quadctl shows it flat.
  201 x 101 samples over whatever size the config gives (1 cm x 2 cm for 2 m x 2 m).
-->
<mujoco model="go1_terrain_rough">
  <include file="scene.xml"/>
  <asset>
    <hfield name="terrain_rough" nrow="101" ncol="201" size="1 1 0.02 0.05"/>
  </asset>
  <worldbody>
    <geom name="terrain_rough" type="hfield" hfield="terrain_rough" pos="2 0 0" condim="3"
          friction="0.6 0.005 0.0001" rgba="0.55 0.5 0.45 1"/>
  </worldbody>
</mujoco>
