<!--
  A slippery patch (quadctl terrain type slippery, docs/terrain-and-pushes.md). quadctl sim turns
  the plane "floor" of scene.xml off at load and the ground is these three boxes, flush with
  z = 0: near (behind terrain.start), the patch (terrain.length along x, the ground's full width)
  and far. The patch has priority 2, above the feet's 1, so its condim, solref, solimp and
  friction act on the feet: sliding friction terrain.patch_friction, torsional and rolling from
  sim.floor_friction. The boxes near and far use the floor's values (the feet's friction wins
  there, as on the floor). The values here are only what a viewer shows.
-->
<mujoco model="go1_terrain_slippery">
  <include file="scene.xml"/>
  <worldbody>
    <geom name="terrain_ground_near" type="box" size="10.5 20 0.5" pos="-9.5 0 -0.5" condim="3"
          friction="0.6 0.005 0.0001" material="floor"/>
    <geom name="terrain_patch" type="box" size="0.5 20 0.5" pos="1.5 0 -0.5" priority="2" condim="6"
          friction="0.2 0.02 0.01" solref="0.01 1" solimp="0.9 0.95 0.001" rgba="0.7 0.8 0.9 1"/>
    <geom name="terrain_ground_far" type="box" size="20 20 0.5" pos="22 0 -0.5" condim="3"
          friction="0.6 0.005 0.0001" material="floor"/>
  </worldbody>
</mujoco>
