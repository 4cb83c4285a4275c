<?xml version="1.0"?>
<!--
  Unitree Go1 model for quadctl (controller side: urdfdom 3.0, Pinocchio).
  Written for quadctl from published figures (docs/model-choices.md, section 3); not a copy of any
  vendor file. Choices (see docs/model-choices.md):
  * Lumped inertials: each moving body carries its fixed children (trunk = trunk + 4 hip rotors
    + IMU = 5.561 kg; hip = hip + thigh rotor; thigh = thigh + calf rotor; calf = calf + foot).
    No rotor or sensor links. Total mass 13.100448 kg.
  * Joint position limits = intersection of the SDK and current-URDF limits
    (hip +-0.863, thigh -0.663..2.966, calf -2.721..-0.888).
  * Foot collision sphere radius 0.02 (URDF value; the menagerie MJCF uses 0.023).
  * Root link is trunk; add the floating base in the user code.
  Keep in sync with go1.xml: tests/cpp/test_model_consistency.cpp checks both.
-->
<robot name="go1">
  <link name="trunk">
    <inertial>
      <origin xyz="0.02086554217 0.001859631361 -0.0004690109693" rpy="0 0 0"/>
      <mass value="5.561"/>
      <inertia ixx="0.01814441878" iyy="0.06799295573" izz="0.07742208169" ixy="-0.0002470562864" ixz="-0.0002910238075" iyz="-4.193019503e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3762 0.0935 0.114"/></geometry>
    </collision>
  </link>

  <!-- IMU frame; its 1 g is in the trunk lump -->
  <joint name="imu_joint" type="fixed">
    <origin xyz="-0.01592 -0.06659 -0.00617" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="imu_link"/>
  </joint>
  <link name="imu_link"/>

  <!-- ==================== FR leg ==================== -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.004916598529 0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.0003993797857" iyy="0.0007334193924" izz="0.0004684220906" ixy="1.459010567e-05" ixz="1.246099119e-06" iyz="-1.57532551e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.663" upper="2.966" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.003047215064 0.01931499504 -0.03050041625" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.004598796461" iyy="0.004689224062" izz="0.0008174478569" ixy="-6.13739128e-05" ixz="-0.0002275291168" iyz="-0.0006108082866"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.721" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.004298622571 0.0009766759045 -0.1461968942" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.001484483955" iyy="0.001497635448" izz="3.606826942e-05" ixy="-6.188266348e-07" ixz="-1.77209168e-05" iyz="-3.566262379e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <!-- foot: no inertial, its 0.06 kg is in the FR_calf lump -->
  <link name="FR_foot">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- ==================== FL leg ==================== -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.004916598529 -0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.0003993797857" iyy="0.0007334193924" izz="0.0004684220906" ixy="-1.459010567e-05" ixz="1.246099119e-06" iyz="1.57532551e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.663" upper="2.966" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.003047215064 -0.01931499504 -0.03050041625" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.004598796461" iyy="0.004689224062" izz="0.0008174478569" ixy="6.13739128e-05" ixz="-0.0002275291168" iyz="0.0006108082866"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.721" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.004298622571 0.0009766759045 -0.1461968942" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.001484483955" iyy="0.001497635448" izz="3.606826942e-05" ixy="-6.188266348e-07" ixz="-1.77209168e-05" iyz="-3.566262379e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <!-- foot: no inertial, its 0.06 kg is in the FL_calf lump -->
  <link name="FL_foot">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- ==================== RR leg ==================== -->
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.004916598529 0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.0003993797857" iyy="0.0007334193924" izz="0.0004684220906" ixy="-1.459010567e-05" ixz="-1.246099119e-06" iyz="-1.57532551e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.663" upper="2.966" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.003047215064 0.01931499504 -0.03050041625" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.004598796461" iyy="0.004689224062" izz="0.0008174478569" ixy="-6.13739128e-05" ixz="-0.0002275291168" iyz="-0.0006108082866"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.721" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.004298622571 0.0009766759045 -0.1461968942" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.001484483955" iyy="0.001497635448" izz="3.606826942e-05" ixy="-6.188266348e-07" ixz="-1.77209168e-05" iyz="-3.566262379e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <!-- foot: no inertial, its 0.06 kg is in the RR_calf lump -->
  <link name="RR_foot">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- ==================== RL leg ==================== -->
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.004916598529 -0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.0003993797857" iyy="0.0007334193924" izz="0.0004684220906" ixy="1.459010567e-05" ixz="-1.246099119e-06" iyz="1.57532551e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.663" upper="2.966" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.003047215064 -0.01931499504 -0.03050041625" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.004598796461" iyy="0.004689224062" izz="0.0008174478569" ixy="6.13739128e-05" ixz="-0.0002275291168" iyz="0.0006108082866"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.721" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.004298622571 0.0009766759045 -0.1461968942" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.001484483955" iyy="0.001497635448" izz="3.606826942e-05" ixy="-6.188266348e-07" ixz="-1.77209168e-05" iyz="-3.566262379e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <!-- foot: no inertial, its 0.06 kg is in the RL_calf lump -->
  <link name="RL_foot">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
