<?xml version="1.0"?>
<!-- A branching quadruped-like tree (for softloco tests). -->
<robot name="quadruped">
  <link name="trunk">
    <inertial>
      <origin xyz="0.01 0 0.005" rpy="0 0 0.05"/>
      <mass value="6.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0.0" iyy="0.12" iyz="0.0" izz="0.14"/>
    </inertial>
  </link>
  <link name="imu">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="trunk"/>
    <child link="imu"/>
    <origin xyz="0 0 0.05" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="fl_hip">
    <inertial>
      <origin xyz="0 0.03 0" rpy="0.0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="fl_thigh">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0001" iyy="0.004" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="fl_calf">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0.0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0.00001" izz="0.0001"/>
    </inertial>
  </link>
  <link name="fl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0.0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="fl_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="fl_hip"/>
    <origin xyz="0.2 0.1 0" rpy="0 0 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="30" velocity="10"/>
  </joint>
  <joint name="fl_thigh_joint" type="revolute">
    <parent link="fl_hip"/>
    <child link="fl_thigh"/>
    <origin xyz="0 0.08 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="fl_calf_joint" type="revolute">
    <parent link="fl_thigh"/>
    <child link="fl_calf"/>
    <origin xyz="0 0 -0.2" rpy="0.05 -0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="fl_foot_joint" type="fixed">
    <parent link="fl_calf"/>
    <child link="fl_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="fr_hip">
    <inertial>
      <origin xyz="0 -0.03 0" rpy="0.1 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="fr_thigh">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.1 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0001" iyy="0.004" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="fr_calf">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0.1 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0.00001" izz="0.0001"/>
    </inertial>
  </link>
  <link name="fr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0.1 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="fr_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="fr_hip"/>
    <origin xyz="0.2 -0.1 0" rpy="0 0 -0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="30" velocity="10"/>
  </joint>
  <joint name="fr_thigh_joint" type="continuous">
    <parent link="fr_hip"/>
    <child link="fr_thigh"/>
    <origin xyz="0 -0.08 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="fr_calf_joint" type="revolute">
    <parent link="fr_thigh"/>
    <child link="fr_calf"/>
    <origin xyz="0 0 -0.2" rpy="0.05 -0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="fr_foot_joint" type="fixed">
    <parent link="fr_calf"/>
    <child link="fr_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="hl_hip">
    <inertial>
      <origin xyz="0 0.03 0" rpy="0.2 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="hl_thigh">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.2 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0001" iyy="0.004" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="hl_calf">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0.2 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0.00001" izz="0.0001"/>
    </inertial>
  </link>
  <link name="hl_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0.2 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="hl_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="hl_hip"/>
    <origin xyz="-0.2 0.1 0" rpy="0 0 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="30" velocity="10"/>
  </joint>
  <joint name="hl_thigh_joint" type="revolute">
    <parent link="hl_hip"/>
    <child link="hl_thigh"/>
    <origin xyz="0 0.08 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="hl_calf_joint" type="revolute">
    <parent link="hl_thigh"/>
    <child link="hl_calf"/>
    <origin xyz="0 0 -0.2" rpy="0.05 -0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="hl_foot_joint" type="fixed">
    <parent link="hl_calf"/>
    <child link="hl_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="hr_hip">
    <inertial>
      <origin xyz="0 -0.03 0" rpy="0.3 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="hr_thigh">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0.3 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0.0001" iyy="0.004" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <link name="hr_calf">
    <inertial>
      <origin xyz="0.005 0 -0.1" rpy="0.3 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0.00001" izz="0.0001"/>
    </inertial>
  </link>
  <link name="hr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0.3 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/>
    </inertial>
  </link>
  <joint name="hr_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="hr_hip"/>
    <origin xyz="-0.2 -0.1 0" rpy="0 0 -0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="30" velocity="10"/>
  </joint>
  <joint name="hr_thigh_joint" type="continuous">
    <parent link="hr_hip"/>
    <child link="hr_thigh"/>
    <origin xyz="0 -0.08 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="hr_calf_joint" type="prismatic">
    <parent link="hr_thigh"/>
    <child link="hr_calf"/>
    <origin xyz="0 0 -0.2" rpy="0.05 -0.1 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2" upper="2" effort="30" velocity="10"/>
  </joint>
  <joint name="hr_foot_joint" type="fixed">
    <parent link="hr_calf"/>
    <child link="hr_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
</robot>
