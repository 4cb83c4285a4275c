<!--
  Go1 on a flat floor, for quadctl (MuJoCo 2.2.2). Headless by default; the visual settings
  only matter if a viewer is attached. No textures or asset files.
  Contact with the floor: the feet have priority 1, so foot-floor contacts use the foot's
  condim/friction/solref/solimp (go1.xml); the other robot geoms use max(0.6, floor) = 0.6.
  So the floor's friction below does NOT reach the feet: the foot-ground friction is the config
  key sim.floor_friction (models/go1/quadctl.yaml), which quadctl sim writes into the four foot
  geoms at load (docs/terrain-and-pushes.md). Terrains: terrain_<type>.xml beside this file.
-->
<mujoco model="go1_scene">
  <include file="go1.xml"/>

  <statistic center="0 0 0.15" extent="0.8"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="-130" elevation="-20" offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <material name="floor" rgba="0.55 0.6 0.65 1" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="floor" condim="3" friction="0.6 0.005 0.0001"/>
  </worldbody>
</mujoco>
