<?xml version="1.0"?>
<!-- A 3-joint arm on a free base, with links welded by fixed joints (for softloco tests). -->
<robot name="arm3">
  <link name="base">
    <inertial>
      <origin xyz="0.01 -0.02 0.05" rpy="0.1 -0.2 0.3"/>
      <mass value="2.5"/>
      <inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.04" iyz="0.0005" izz="0.05"/>
    </inertial>
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual>
  </link>
  <!-- A massive mount welded to the base; the shoulder hangs from it. -->
  <link name="mount">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.12 0.01 -0.01" rpy="0.3 0.2 -0.1"/>
      <mass value="0.8"/>
      <inertia ixx="0.0003" ixy="0.00001" ixz="0.00002" iyy="0.004" iyz="-0.00001" izz="0.0042"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <!-- Sensor link with mass, welded to the slider, and a massless tool frame below it. -->
  <link name="sensor">
    <inertial>
      <origin xyz="0.005 0.003 0.01" rpy="0.5 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <link name="tool"/>

  <joint name="base_to_mount" type="fixed">
    <parent link="base"/>
    <child link="mount"/>
    <origin xyz="0.05 0 0.08" rpy="0 0 0.7853981633974483"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="mount"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.04" rpy="0.2 0.1 -0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
    <dynamics damping="0.1" friction="0.0"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <joint name="wrist_slide" type="prismatic">
    <parent link="forearm"/>
    <child link="slider"/>
    <origin xyz="0.25 0 0" rpy="-0.4 0.3 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="20" velocity="1"/>
  </joint>
  <joint name="slider_to_sensor" type="fixed">
    <parent link="slider"/>
    <child link="sensor"/>
    <origin xyz="0.04 0.01 0" rpy="0 0.3 0"/>
  </joint>
  <joint name="sensor_to_tool" type="fixed">
    <parent link="sensor"/>
    <child link="tool"/>
    <origin xyz="0.02 0 0.01" rpy="0.1 0.2 0.3"/>
  </joint>
  <!-- Elements softloco ignores; the nested <joint> must not be read as a joint. -->
  <transmission name="shoulder_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="forearm"><material>Gazebo/Blue</material></gazebo>
</robot>
