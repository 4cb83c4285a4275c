<!--
  Unitree Go1 for MuJoCo 2.2.2 (quadctl simulation side).
  Written for quadctl from published figures (docs/model-choices.md, section 3); not a copy of
  any vendor file.
  Same bodies, joint names, inertials (principal axes of the URDF tensor), joint limits and collision
  primitives as go1.urdf; tests/cpp/test_model_consistency.cpp checks that.
  Choices (see docs/model-choices.md):
  * lumped inertials: trunk 5.561 kg includes the 4 hip rotors and the IMU; total 13.100448 kg.
    Each <inertial> gives quat + diaginertia = the principal axes of the URDF tensor, computed in
    double precision (the comment above it holds the same tensor as fullinertia, ixx iyy izz ixy
    ixz iyz). fullinertia itself is not used because MuJoCo 2.2.2 decomposes it only to ~1e-8
    relative (up to 9e-10 kg m^2 off on the trunk);
  * joint limits = SDK / current-URDF intersection; foot sphere radius 0.02;
  * armature = N^2 * I_rotor (N = 6 hip/thigh, 9 calf; I_rotor = 0.000111842);
  * damping 0.01, frictionloss 0.2 (same as the URDF <dynamics>);
  * motor actuators (gear 1): the controller computes the joint torque itself;
  * 2.2.2 schema: autolimits kept, no kv / implicitfast / gravcomp.
-->
<mujoco model="go1">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <!-- 0.5 ms step: resolves stiff PD gains on the light calf (armature 0.009) with Euler.
       Elliptic cone + impratio 100 (as in menagerie): friction constraints are solved much
       harder than the normal ones, which stops the feet creeping under stance. -->
  <option timestep="0.0005" cone="elliptic" impratio="100"/>

  <default>
    <default class="go1">
      <joint damping="0.01" frictionloss="0.2"/>
      <geom condim="3" friction="0.6 0.02 0.01" rgba="0.35 0.35 0.38 1"/>
      <site group="5" rgba="1 0 0 0.3"/>
      <default class="hip">
        <joint axis="1 0 0" range="-0.863 0.863" armature="0.00403"/>
        <motor ctrlrange="-23.7 23.7" forcerange="-23.7 23.7"/>
      </default>
      <default class="thigh">
        <joint axis="0 1 0" range="-0.663 2.966" armature="0.00403"/>
        <motor ctrlrange="-23.7 23.7" forcerange="-23.7 23.7"/>
      </default>
      <default class="calf">
        <joint axis="0 1 0" range="-2.721 -0.888" armature="0.00906"/>
        <motor ctrlrange="-35.55 35.55" forcerange="-35.55 35.55"/>
      </default>
      <!-- foot: priority 1 so its condim/friction/solref/solimp win over the floor's;
           condim 6 adds torsional and rolling friction (0.02, 0.01). -->
      <default class="foot">
        <geom type="sphere" size="0.02" pos="0 0 -0.213" condim="6" priority="1"
              friction="0.8 0.02 0.01" solref="0.01 1" solimp="0.9 0.95 0.001" rgba="0.1 0.1 0.1 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="trunk" childclass="go1">
      <freejoint/>
      <!-- fullinertia 0.01814441878 0.06799295573 0.07742208169 -0.0002470562864 -0.0002910238075 -4.193019503e-05 -->
      <inertial pos="0.02086554217 0.001859631361 -0.0004690109693" mass="5.561"
                quat="0.9999915906079169 0.002152873184585672 -0.0024510055813730496 0.0024852408615116056"
                diaginertia="0.01814176364000817 0.06799400630998689 0.07742368625000494"/>
      <geom name="trunk" type="box" size="0.1881 0.04675 0.057"/>
      <site name="imu" pos="-0.01592 -0.06659 -0.00617" size="0.005"/>

      <body name="FR_hip" pos="0.1881 -0.04675 0">
        <!-- fullinertia 0.0003993797857 0.0007334193924 0.0004684220906 1.459010567e-05 1.246099119e-06 -1.57532551e-06 -->
        <inertial pos="-0.004916598529 0.00762615 -8.865e-05" mass="0.68"
                  quat="0.7087813437911178 0.7050276635421135 -0.008707613932228339 -0.022117364074700666"
                  diaginertia="0.00039871897816788637 0.00046843815341024935 0.0007340641371218643"/>
        <joint name="FR_hip_joint" class="hip"/>
        <geom name="FR_hip" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" zaxis="0 1 0"/>
        <body name="FR_thigh" pos="0 -0.08 0">
          <!-- fullinertia 0.004598796461 0.004689224062 0.0008174478569 -6.13739128e-05 -0.0002275291168 -0.0006108082866 -->
          <inertial pos="-0.003047215064 0.01931499504 -0.03050041625" mass="1.009"
                    quat="0.5134663410680668 -0.5161474636919416 -0.5519773116647775 -0.4065281782630484"
                    diaginertia="0.0007092681372853823 0.004609028688851881 0.00478717155376274"/>
          <joint name="FR_thigh_joint" class="thigh"/>
          <geom name="FR_thigh" type="box" size="0.017 0.01225 0.1065" pos="0 0 -0.1065"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <!-- fullinertia 0.001484483955 0.001497635448 3.606826942e-05 -6.188266348e-07 -1.77209168e-05 -3.566262379e-06 -->
            <inertial pos="0.004298622571 0.0009766759045 -0.1461968942" mass="0.195862"
                      quat="0.5134778005403531 -0.49239921529928615 -0.5084221179293102 -0.4851706000214391"
                      diaginertia="3.584275584048353e-05 0.0014846752250532566 0.0014976696915262604"/>
            <joint name="FR_calf_joint" class="calf"/>
            <geom name="FR_calf" type="box" size="0.008 0.008 0.1065" pos="0 0 -0.1065"/>
            <geom name="FR_foot" class="foot"/>
            <site name="FR_foot" pos="0 0 -0.213" size="0.025"/>
          </body>
        </body>
      </body>

      <body name="FL_hip" pos="0.1881 0.04675 0">
        <!-- fullinertia 0.0003993797857 0.0007334193924 0.0004684220906 -1.459010567e-05 1.246099119e-06 1.57532551e-06 -->
        <inertial pos="-0.004916598529 -0.00762615 -8.865e-05" mass="0.68"
                  quat="0.7087813437911178 -0.7050276635421135 -0.008707613932228339 0.022117364074700666"
                  diaginertia="0.00039871897816788637 0.00046843815341024935 0.0007340641371218643"/>
        <joint name="FL_hip_joint" class="hip"/>
        <geom name="FL_hip" type="cylinder" size="0.046 0.02" pos="0 0.08 0" zaxis="0 1 0"/>
        <body name="FL_thigh" pos="0 0.08 0">
          <!-- fullinertia 0.004598796461 0.004689224062 0.0008174478569 6.13739128e-05 -0.0002275291168 0.0006108082866 -->
          <inertial pos="-0.003047215064 -0.01931499504 -0.03050041625" mass="1.009"
                    quat="0.5161474636919416 -0.5134663410680668 -0.4065281782630483 -0.5519773116647775"
                    diaginertia="0.0007092681372853824 0.00460902868885188 0.0047871715537627394"/>
          <joint name="FL_thigh_joint" class="thigh"/>
          <geom name="FL_thigh" type="box" size="0.017 0.01225 0.1065" pos="0 0 -0.1065"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <!-- fullinertia 0.001484483955 0.001497635448 3.606826942e-05 -6.188266348e-07 -1.77209168e-05 -3.566262379e-06 -->
            <inertial pos="0.004298622571 0.0009766759045 -0.1461968942" mass="0.195862"
                      quat="0.5134778005403531 -0.49239921529928615 -0.5084221179293102 -0.4851706000214391"
                      diaginertia="3.584275584048353e-05 0.0014846752250532566 0.0014976696915262604"/>
            <joint name="FL_calf_joint" class="calf"/>
            <geom name="FL_calf" type="box" size="0.008 0.008 0.1065" pos="0 0 -0.1065"/>
            <geom name="FL_foot" class="foot"/>
            <site name="FL_foot" pos="0 0 -0.213" size="0.025"/>
          </body>
        </body>
      </body>

      <body name="RR_hip" pos="-0.1881 -0.04675 0">
        <!-- fullinertia 0.0003993797857 0.0007334193924 0.0004684220906 -1.459010567e-05 -1.246099119e-06 -1.57532551e-06 -->
        <inertial pos="0.004916598529 0.00762615 -8.865e-05" mass="0.68"
                  quat="0.7087813437911178 0.7050276635421135 0.008707613932228339 0.022117364074700666"
                  diaginertia="0.00039871897816788637 0.00046843815341024935 0.0007340641371218643"/>
        <joint name="RR_hip_joint" class="hip"/>
        <geom name="RR_hip" type="cylinder" size="0.046 0.02" pos="0 -0.08 0" zaxis="0 1 0"/>
        <body name="RR_thigh" pos="0 -0.08 0">
          <!-- fullinertia 0.004598796461 0.004689224062 0.0008174478569 -6.13739128e-05 -0.0002275291168 -0.0006108082866 -->
          <inertial pos="-0.003047215064 0.01931499504 -0.03050041625" mass="1.009"
                    quat="0.5134663410680668 -0.5161474636919416 -0.5519773116647775 -0.4065281782630484"
                    diaginertia="0.0007092681372853823 0.004609028688851881 0.00478717155376274"/>
          <joint name="RR_thigh_joint" class="thigh"/>
          <geom name="RR_thigh" type="box" size="0.017 0.01225 0.1065" pos="0 0 -0.1065"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <!-- fullinertia 0.001484483955 0.001497635448 3.606826942e-05 -6.188266348e-07 -1.77209168e-05 -3.566262379e-06 -->
            <inertial pos="0.004298622571 0.0009766759045 -0.1461968942" mass="0.195862"
                      quat="0.5134778005403531 -0.49239921529928615 -0.5084221179293102 -0.4851706000214391"
                      diaginertia="3.584275584048353e-05 0.0014846752250532566 0.0014976696915262604"/>
            <joint name="RR_calf_joint" class="calf"/>
            <geom name="RR_calf" type="box" size="0.008 0.008 0.1065" pos="0 0 -0.1065"/>
            <geom name="RR_foot" class="foot"/>
            <site name="RR_foot" pos="0 0 -0.213" size="0.025"/>
          </body>
        </body>
      </body>

      <body name="RL_hip" pos="-0.1881 0.04675 0">
        <!-- fullinertia 0.0003993797857 0.0007334193924 0.0004684220906 1.459010567e-05 -1.246099119e-06 1.57532551e-06 -->
        <inertial pos="0.004916598529 -0.00762615 -8.865e-05" mass="0.68"
                  quat="0.7087813437911178 -0.7050276635421135 0.008707613932228339 -0.022117364074700666"
                  diaginertia="0.00039871897816788637 0.00046843815341024935 0.0007340641371218643"/>
        <joint name="RL_hip_joint" class="hip"/>
        <geom name="RL_hip" type="cylinder" size="0.046 0.02" pos="0 0.08 0" zaxis="0 1 0"/>
        <body name="RL_thigh" pos="0 0.08 0">
          <!-- fullinertia 0.004598796461 0.004689224062 0.0008174478569 6.13739128e-05 -0.0002275291168 0.0006108082866 -->
          <inertial pos="-0.003047215064 -0.01931499504 -0.03050041625" mass="1.009"
                    quat="0.5161474636919416 -0.5134663410680668 -0.4065281782630483 -0.5519773116647775"
                    diaginertia="0.0007092681372853824 0.00460902868885188 0.0047871715537627394"/>
          <joint name="RL_thigh_joint" class="thigh"/>
          <geom name="RL_thigh" type="box" size="0.017 0.01225 0.1065" pos="0 0 -0.1065"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <!-- fullinertia 0.001484483955 0.001497635448 3.606826942e-05 -6.188266348e-07 -1.77209168e-05 -3.566262379e-06 -->
            <inertial pos="0.004298622571 0.0009766759045 -0.1461968942" mass="0.195862"
                      quat="0.5134778005403531 -0.49239921529928615 -0.5084221179293102 -0.4851706000214391"
                      diaginertia="3.584275584048353e-05 0.0014846752250532566 0.0014976696915262604"/>
            <joint name="RL_calf_joint" class="calf"/>
            <geom name="RL_calf" type="box" size="0.008 0.008 0.1065" pos="0 0 -0.1065"/>
            <geom name="RL_foot" class="foot"/>
            <site name="RL_foot" pos="0 0 -0.213" size="0.025"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- SDK order: FR, FL, RR, RL x (hip, thigh, calf); ctrl = joint torque in Nm -->
  <actuator>
    <motor name="FR_hip" joint="FR_hip_joint" class="hip" gear="1"/>
    <motor name="FR_thigh" joint="FR_thigh_joint" class="thigh" gear="1"/>
    <motor name="FR_calf" joint="FR_calf_joint" class="calf" gear="1"/>
    <motor name="FL_hip" joint="FL_hip_joint" class="hip" gear="1"/>
    <motor name="FL_thigh" joint="FL_thigh_joint" class="thigh" gear="1"/>
    <motor name="FL_calf" joint="FL_calf_joint" class="calf" gear="1"/>
    <motor name="RR_hip" joint="RR_hip_joint" class="hip" gear="1"/>
    <motor name="RR_thigh" joint="RR_thigh_joint" class="thigh" gear="1"/>
    <motor name="RR_calf" joint="RR_calf_joint" class="calf" gear="1"/>
    <motor name="RL_hip" joint="RL_hip_joint" class="hip" gear="1"/>
    <motor name="RL_thigh" joint="RL_thigh_joint" class="thigh" gear="1"/>
    <motor name="RL_calf" joint="RL_calf_joint" class="calf" gear="1"/>
  </actuator>

  <sensor>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_acc" site="imu"/>
    <framepos name="trunk_pos" objtype="xbody" objname="trunk"/>
    <framelinvel name="trunk_linvel" objtype="xbody" objname="trunk"/>
    <touch name="FR_touch" site="FR_foot"/>
    <touch name="FL_touch" site="FL_foot"/>
    <touch name="RR_touch" site="RR_foot"/>
    <touch name="RL_touch" site="RL_foot"/>
  </sensor>

  <!-- home: (0, 0.9, -1.8) per leg; foot centres 0.264806 below the trunk origin, so with
       r = 0.02 the feet touch the floor at trunk z = 0.284806. -->
  <keyframe>
    <key name="home" qpos="0 0 0.285 1 0 0 0  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8  0 0.9 -1.8"/>
  </keyframe>
</mujoco>
