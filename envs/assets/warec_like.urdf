<?xml version="1.0"?>
<robot name="warec_like">
  <material name="grey"><color rgba="0.6 0.6 0.65 1"/></material>
  <link name="trunk">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="47.12"/><inertia ixx="0.87692" ixy="0" ixz="0" iyy="1.92992" iyz="0" izz="2.27862"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.465 0.283 0.22"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.465 0.283 0.22"/></geometry></collision>
    <visual><origin xyz="0.2729 0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.2729 0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry></collision>
    <visual><origin xyz="0.2729 -0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.2729 -0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry></collision>
    <visual><origin xyz="-0.2729 0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.2729 0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry></collision>
    <visual><origin xyz="-0.2729 -0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.2729 -0.164905 0" rpy="0 0 0"/><geometry><cylinder radius="0.057" length="0.14"/></geometry></collision>
  </link>
  <link name="FL_hip_roll_link">
    <inertial><origin xyz="0.09652 -0.01238 0.00771" rpy="0 0 0"/><mass value="2.4001"/><inertia ixx="0.0102206258" ixy="0" ixz="0" iyy="0.0175481311" iyz="0" izz="0.018887987"/></inertial>
    <visual><origin xyz="0.088 -0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.088 -0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry></collision>
  </link>
  <joint name="FL_hip_roll" type="revolute"><parent link="trunk"/><child link="FL_hip_roll_link"/><origin xyz="0.2729 0.164905 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.890117919" upper="2.58308729" effort="300" velocity="6"/></joint>
  <link name="FL_hip_pitch_link">
    <inertial><origin xyz="0.07045 0.00091 0" rpy="0 0 0"/><mass value="8.64"/><inertia ixx="0.02903112" ixy="0" ixz="0" iyy="0.05288328" iyz="0" izz="0.0611784"/></inertial>
    <visual><origin xyz="0 0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry></collision>
    <visual><origin xyz="0.1215 0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.1215 0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry></collision>
  </link>
  <joint name="FL_hip_pitch" type="revolute"><parent link="FL_hip_roll_link"/><child link="FL_hip_pitch_link"/><origin xyz="0.169 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8675023" upper="1.8675023" effort="300" velocity="6"/></joint>
  <link name="FL_hip_yaw_link">
    <inertial><origin xyz="0.02905 -0.01113 -0.0199" rpy="0 0 0"/><mass value="1.72"/><inertia ixx="0.00629012027" ixy="0" ixz="0" iyy="0.00424051667" iyz="0" izz="0.00590699027"/></inertial>
    <visual><origin xyz="0.058 -0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.058 -0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry></collision>
  </link>
  <joint name="FL_hip_yaw" type="revolute"><parent link="FL_hip_pitch_link"/><child link="FL_hip_yaw_link"/><origin xyz="0.241 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="FL_knee_pitch_link">
    <inertial><origin xyz="0.06496 -0.00027 0.02134" rpy="0 0 0"/><mass value="5.72"/><inertia ixx="0.0222064891" ixy="0" ixz="0" iyy="0.0329437728" iyz="0" izz="0.0337002618"/></inertial>
    <visual><origin xyz="0 0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry></collision>
    <visual><origin xyz="0.10795 0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.10795 0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry></collision>
  </link>
  <joint name="FL_knee_pitch" type="revolute"><parent link="FL_hip_yaw_link"/><child link="FL_knee_pitch_link"/><origin xyz="0.07804 0 -0.046" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.663225116" upper="2.84488668" effort="300" velocity="6"/></joint>
  <link name="FL_ankle_yaw_link">
    <inertial><origin xyz="0.02873 -0.00909 0" rpy="0 0 0"/><mass value="1.16"/><inertia ixx="0.00278748" ixy="0" ixz="0" iyy="0.00183862417" iyz="0" izz="0.00306010417"/></inertial>
    <visual><origin xyz="0.05775 -0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.05775 -0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry></collision>
  </link>
  <joint name="FL_ankle_yaw" type="revolute"><parent link="FL_knee_pitch_link"/><child link="FL_ankle_yaw_link"/><origin xyz="0.213 0 0.046" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="FL_ankle_pitch_link">
    <inertial><origin xyz="0.07672 0.0017 -0.00215" rpy="0 0 0"/><mass value="5.06"/><inertia ixx="0.0160908" ixy="0" ixz="0" iyy="0.0268386617" iyz="0" izz="0.0282352217"/></inertial>
    <visual><origin xyz="0 0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry></collision>
    <visual><origin xyz="0.1075 0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.1075 0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry></collision>
  </link>
  <joint name="FL_ankle_pitch" type="revolute"><parent link="FL_ankle_yaw_link"/><child link="FL_ankle_pitch_link"/><origin xyz="0.08 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6231562" upper="1.6231562" effort="300" velocity="6"/></joint>
  <link name="FL_ankle_roll_link">
    <inertial><origin xyz="0.02816 0 0.01007" rpy="0 0 0"/><mass value="0.82"/><inertia ixx="0.00163676373" ixy="0" ixz="0" iyy="0.00188770833" iyz="0" izz="0.00114319207"/></inertial>
    <visual><origin xyz="0.0225 0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.0225 0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry></collision>
  </link>
  <joint name="FL_ankle_roll" type="revolute"><parent link="FL_ankle_pitch_link"/><child link="FL_ankle_roll_link"/><origin xyz="0.154 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.85004901" upper="1.85004901" effort="300" velocity="6"/></joint>
  <link name="FL_foot">
    <inertial><origin xyz="0.02635 0 0.00972" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.007578125" ixy="0" ixz="0" iyy="0.00644137625" iyz="0" izz="0.00136325125"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
    <visual><origin xyz="0.03755 0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.03755 0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry></collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed"><parent link="FL_ankle_roll_link"/><child link="FL_foot"/><origin xyz="0.0955 0 0" rpy="0 0 0"/></joint>
  <link name="FR_hip_roll_link">
    <inertial><origin xyz="0.09652 0.01238 0.00771" rpy="0 0 0"/><mass value="2.4001"/><inertia ixx="0.0102206258" ixy="0" ixz="0" iyy="0.0175481311" iyz="0" izz="0.018887987"/></inertial>
    <visual><origin xyz="0.088 0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.088 0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry></collision>
  </link>
  <joint name="FR_hip_roll" type="revolute"><parent link="trunk"/><child link="FR_hip_roll_link"/><origin xyz="0.2729 -0.164905 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.58308729" upper="0.890117919" effort="300" velocity="6"/></joint>
  <link name="FR_hip_pitch_link">
    <inertial><origin xyz="0.07045 -0.00091 0" rpy="0 0 0"/><mass value="8.64"/><inertia ixx="0.02903112" ixy="0" ixz="0" iyy="0.05288328" iyz="0" izz="0.0611784"/></inertial>
    <visual><origin xyz="0 -0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry></collision>
    <visual><origin xyz="0.1215 -0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.1215 -0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry></collision>
  </link>
  <joint name="FR_hip_pitch" type="revolute"><parent link="FR_hip_roll_link"/><child link="FR_hip_pitch_link"/><origin xyz="0.169 -0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8675023" upper="1.8675023" effort="300" velocity="6"/></joint>
  <link name="FR_hip_yaw_link">
    <inertial><origin xyz="0.02905 0.01113 -0.0199" rpy="0 0 0"/><mass value="1.72"/><inertia ixx="0.00629012027" ixy="0" ixz="0" iyy="0.00424051667" iyz="0" izz="0.00590699027"/></inertial>
    <visual><origin xyz="0.058 0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.058 0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry></collision>
  </link>
  <joint name="FR_hip_yaw" type="revolute"><parent link="FR_hip_pitch_link"/><child link="FR_hip_yaw_link"/><origin xyz="0.241 -0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="FR_knee_pitch_link">
    <inertial><origin xyz="0.06496 0.00027 0.02134" rpy="0 0 0"/><mass value="5.72"/><inertia ixx="0.0222064891" ixy="0" ixz="0" iyy="0.0329437728" iyz="0" izz="0.0337002618"/></inertial>
    <visual><origin xyz="0 -0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry></collision>
    <visual><origin xyz="0.10795 -0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.10795 -0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry></collision>
  </link>
  <joint name="FR_knee_pitch" type="revolute"><parent link="FR_hip_yaw_link"/><child link="FR_knee_pitch_link"/><origin xyz="0.07804 -0 -0.046" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.663225116" upper="2.84488668" effort="300" velocity="6"/></joint>
  <link name="FR_ankle_yaw_link">
    <inertial><origin xyz="0.02873 0.00909 0" rpy="0 0 0"/><mass value="1.16"/><inertia ixx="0.00278748" ixy="0" ixz="0" iyy="0.00183862417" iyz="0" izz="0.00306010417"/></inertial>
    <visual><origin xyz="0.05775 0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.05775 0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry></collision>
  </link>
  <joint name="FR_ankle_yaw" type="revolute"><parent link="FR_knee_pitch_link"/><child link="FR_ankle_yaw_link"/><origin xyz="0.213 -0 0.046" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="FR_ankle_pitch_link">
    <inertial><origin xyz="0.07672 -0.0017 -0.00215" rpy="0 0 0"/><mass value="5.06"/><inertia ixx="0.0160908" ixy="0" ixz="0" iyy="0.0268386617" iyz="0" izz="0.0282352217"/></inertial>
    <visual><origin xyz="0 -0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry></collision>
    <visual><origin xyz="0.1075 -0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.1075 -0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry></collision>
  </link>
  <joint name="FR_ankle_pitch" type="revolute"><parent link="FR_ankle_yaw_link"/><child link="FR_ankle_pitch_link"/><origin xyz="0.08 -0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6231562" upper="1.6231562" effort="300" velocity="6"/></joint>
  <link name="FR_ankle_roll_link">
    <inertial><origin xyz="0.02816 -0 0.01007" rpy="0 0 0"/><mass value="0.82"/><inertia ixx="0.00163676373" ixy="0" ixz="0" iyy="0.00188770833" iyz="0" izz="0.00114319207"/></inertial>
    <visual><origin xyz="0.0225 -0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.0225 -0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry></collision>
  </link>
  <joint name="FR_ankle_roll" type="revolute"><parent link="FR_ankle_pitch_link"/><child link="FR_ankle_roll_link"/><origin xyz="0.154 -0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.85004901" upper="1.85004901" effort="300" velocity="6"/></joint>
  <link name="FR_foot">
    <inertial><origin xyz="0.02635 -0 0.00972" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.007578125" ixy="0" ixz="0" iyy="0.00644137625" iyz="0" izz="0.00136325125"/></inertial>
    <visual><origin xyz="0 -0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 -0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
    <visual><origin xyz="0.03755 -0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0.03755 -0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry></collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed"><parent link="FR_ankle_roll_link"/><child link="FR_foot"/><origin xyz="0.0955 -0 0" rpy="0 0 0"/></joint>
  <link name="RL_hip_roll_link">
    <inertial><origin xyz="-0.09652 -0.01238 0.00771" rpy="0 0 0"/><mass value="2.4001"/><inertia ixx="0.0102206258" ixy="0" ixz="0" iyy="0.0175481311" iyz="0" izz="0.018887987"/></inertial>
    <visual><origin xyz="-0.088 -0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.088 -0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry></collision>
  </link>
  <joint name="RL_hip_roll" type="revolute"><parent link="trunk"/><child link="RL_hip_roll_link"/><origin xyz="-0.2729 0.164905 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.58308729" upper="0.890117919" effort="300" velocity="6"/></joint>
  <link name="RL_hip_pitch_link">
    <inertial><origin xyz="-0.07045 0.00091 0" rpy="0 0 0"/><mass value="8.64"/><inertia ixx="0.02903112" ixy="0" ixz="0" iyy="0.05288328" iyz="0" izz="0.0611784"/></inertial>
    <visual><origin xyz="-0 0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry></collision>
    <visual><origin xyz="-0.1215 0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.1215 0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry></collision>
  </link>
  <joint name="RL_hip_pitch" type="revolute"><parent link="RL_hip_roll_link"/><child link="RL_hip_pitch_link"/><origin xyz="-0.169 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8675023" upper="1.8675023" effort="300" velocity="6"/></joint>
  <link name="RL_hip_yaw_link">
    <inertial><origin xyz="-0.02905 -0.01113 -0.0199" rpy="0 0 0"/><mass value="1.72"/><inertia ixx="0.00629012027" ixy="0" ixz="0" iyy="0.00424051667" iyz="0" izz="0.00590699027"/></inertial>
    <visual><origin xyz="-0.058 -0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.058 -0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry></collision>
  </link>
  <joint name="RL_hip_yaw" type="revolute"><parent link="RL_hip_pitch_link"/><child link="RL_hip_yaw_link"/><origin xyz="-0.241 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="RL_knee_pitch_link">
    <inertial><origin xyz="-0.06496 -0.00027 0.02134" rpy="0 0 0"/><mass value="5.72"/><inertia ixx="0.0222064891" ixy="0" ixz="0" iyy="0.0329437728" iyz="0" izz="0.0337002618"/></inertial>
    <visual><origin xyz="-0 0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry></collision>
    <visual><origin xyz="-0.10795 0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.10795 0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry></collision>
  </link>
  <joint name="RL_knee_pitch" type="revolute"><parent link="RL_hip_yaw_link"/><child link="RL_knee_pitch_link"/><origin xyz="-0.07804 0 -0.046" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.84488668" upper="0.663225116" effort="300" velocity="6"/></joint>
  <link name="RL_ankle_yaw_link">
    <inertial><origin xyz="-0.02873 -0.00909 0" rpy="0 0 0"/><mass value="1.16"/><inertia ixx="0.00278748" ixy="0" ixz="0" iyy="0.00183862417" iyz="0" izz="0.00306010417"/></inertial>
    <visual><origin xyz="-0.05775 -0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.05775 -0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry></collision>
  </link>
  <joint name="RL_ankle_yaw" type="revolute"><parent link="RL_knee_pitch_link"/><child link="RL_ankle_yaw_link"/><origin xyz="-0.213 0 0.046" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="RL_ankle_pitch_link">
    <inertial><origin xyz="-0.07672 0.0017 -0.00215" rpy="0 0 0"/><mass value="5.06"/><inertia ixx="0.0160908" ixy="0" ixz="0" iyy="0.0268386617" iyz="0" izz="0.0282352217"/></inertial>
    <visual><origin xyz="-0 0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry></collision>
    <visual><origin xyz="-0.1075 0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.1075 0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry></collision>
  </link>
  <joint name="RL_ankle_pitch" type="revolute"><parent link="RL_ankle_yaw_link"/><child link="RL_ankle_pitch_link"/><origin xyz="-0.08 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6231562" upper="1.6231562" effort="300" velocity="6"/></joint>
  <link name="RL_ankle_roll_link">
    <inertial><origin xyz="-0.02816 0 0.01007" rpy="0 0 0"/><mass value="0.82"/><inertia ixx="0.00163676373" ixy="0" ixz="0" iyy="0.00188770833" iyz="0" izz="0.00114319207"/></inertial>
    <visual><origin xyz="-0.0225 0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.0225 0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry></collision>
  </link>
  <joint name="RL_ankle_roll" type="revolute"><parent link="RL_ankle_pitch_link"/><child link="RL_ankle_roll_link"/><origin xyz="-0.154 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.85004901" upper="1.85004901" effort="300" velocity="6"/></joint>
  <link name="RL_foot">
    <inertial><origin xyz="-0.02635 0 0.00972" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.007578125" ixy="0" ixz="0" iyy="0.00644137625" iyz="0" izz="0.00136325125"/></inertial>
    <visual><origin xyz="-0 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
    <visual><origin xyz="-0.03755 0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.03755 0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry></collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed"><parent link="RL_ankle_roll_link"/><child link="RL_foot"/><origin xyz="-0.0955 0 0" rpy="0 0 0"/></joint>
  <link name="RR_hip_roll_link">
    <inertial><origin xyz="-0.09652 0.01238 0.00771" rpy="0 0 0"/><mass value="2.4001"/><inertia ixx="0.0102206258" ixy="0" ixz="0" iyy="0.0175481311" iyz="0" izz="0.018887987"/></inertial>
    <visual><origin xyz="-0.088 0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.088 0.01 0" rpy="0 0 0"/><geometry><box size="0.256 0.17 0.149"/></geometry></collision>
  </link>
  <joint name="RR_hip_roll" type="revolute"><parent link="trunk"/><child link="RR_hip_roll_link"/><origin xyz="-0.2729 -0.164905 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.890117919" upper="2.58308729" effort="300" velocity="6"/></joint>
  <link name="RR_hip_pitch_link">
    <inertial><origin xyz="-0.07045 -0.00091 0" rpy="0 0 0"/><mass value="8.64"/><inertia ixx="0.02903112" ixy="0" ixz="0" iyy="0.05288328" iyz="0" izz="0.0611784"/></inertial>
    <visual><origin xyz="-0 -0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 -0.0155 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.078" length="0.161"/></geometry></collision>
    <visual><origin xyz="-0.1215 -0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.1215 -0.0155 0" rpy="0 0 0"/><geometry><box size="0.243 0.161 0.12"/></geometry></collision>
  </link>
  <joint name="RR_hip_pitch" type="revolute"><parent link="RR_hip_roll_link"/><child link="RR_hip_pitch_link"/><origin xyz="-0.169 -0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8675023" upper="1.8675023" effort="300" velocity="6"/></joint>
  <link name="RR_hip_yaw_link">
    <inertial><origin xyz="-0.02905 0.01113 -0.0199" rpy="0 0 0"/><mass value="1.72"/><inertia ixx="0.00629012027" ixy="0" ixz="0" iyy="0.00424051667" iyz="0" izz="0.00590699027"/></inertial>
    <visual><origin xyz="-0.058 0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.058 0.0091 -0.0205" rpy="0 0 0"/><geometry><box size="0.116 0.1666 0.127"/></geometry></collision>
  </link>
  <joint name="RR_hip_yaw" type="revolute"><parent link="RR_hip_pitch_link"/><child link="RR_hip_yaw_link"/><origin xyz="-0.241 -0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="RR_knee_pitch_link">
    <inertial><origin xyz="-0.06496 0.00027 0.02134" rpy="0 0 0"/><mass value="5.72"/><inertia ixx="0.0222064891" ixy="0" ixz="0" iyy="0.0329437728" iyz="0" izz="0.0337002618"/></inertial>
    <visual><origin xyz="-0 -0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 -0.0124 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.1552"/></geometry></collision>
    <visual><origin xyz="-0.10795 -0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.10795 -0.0124 0.03" rpy="0 0 0"/><geometry><box size="0.2159 0.1552 0.15"/></geometry></collision>
  </link>
  <joint name="RR_knee_pitch" type="revolute"><parent link="RR_hip_yaw_link"/><child link="RR_knee_pitch_link"/><origin xyz="-0.07804 -0 -0.046" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.84488668" upper="0.663225116" effort="300" velocity="6"/></joint>
  <link name="RR_ankle_yaw_link">
    <inertial><origin xyz="-0.02873 0.00909 0" rpy="0 0 0"/><mass value="1.16"/><inertia ixx="0.00278748" ixy="0" ixz="0" iyy="0.00183862417" iyz="0" izz="0.00306010417"/></inertial>
    <visual><origin xyz="-0.05775 0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.05775 0.0062 0" rpy="0 0 0"/><geometry><box size="0.1045 0.144 0.09"/></geometry></collision>
  </link>
  <joint name="RR_ankle_yaw" type="revolute"><parent link="RR_knee_pitch_link"/><child link="RR_ankle_yaw_link"/><origin xyz="-0.213 -0 0.046" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-3.14159265" upper="3.14159265" effort="300" velocity="6"/></joint>
  <link name="RR_ankle_pitch_link">
    <inertial><origin xyz="-0.07672 -0.0017 -0.00215" rpy="0 0 0"/><mass value="5.06"/><inertia ixx="0.0160908" ixy="0" ixz="0" iyy="0.0268386617" iyz="0" izz="0.0282352217"/></inertial>
    <visual><origin xyz="-0 -0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 -0.011 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.061" length="0.144"/></geometry></collision>
    <visual><origin xyz="-0.1075 -0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.1075 -0.011 -0.016" rpy="0 0 0"/><geometry><box size="0.215 0.144 0.132"/></geometry></collision>
  </link>
  <joint name="RR_ankle_pitch" type="revolute"><parent link="RR_ankle_yaw_link"/><child link="RR_ankle_pitch_link"/><origin xyz="-0.08 -0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6231562" upper="1.6231562" effort="300" velocity="6"/></joint>
  <link name="RR_ankle_roll_link">
    <inertial><origin xyz="-0.02816 -0 0.01007" rpy="0 0 0"/><mass value="0.82"/><inertia ixx="0.00163676373" ixy="0" ixz="0" iyy="0.00188770833" iyz="0" izz="0.00114319207"/></inertial>
    <visual><origin xyz="-0.0225 -0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.0225 -0.0001 0" rpy="0 0 0"/><geometry><box size="0.101 0.0808 0.132"/></geometry></collision>
  </link>
  <joint name="RR_ankle_roll" type="revolute"><parent link="RR_ankle_pitch_link"/><child link="RR_ankle_roll_link"/><origin xyz="-0.154 -0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.85004901" upper="1.85004901" effort="300" velocity="6"/></joint>
  <link name="RR_foot">
    <inertial><origin xyz="-0.02635 -0 0.00972" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.007578125" ixy="0" ixz="0" iyy="0.00644137625" iyz="0" izz="0.00136325125"/></inertial>
    <visual><origin xyz="-0 -0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0 -0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
    <visual><origin xyz="-0.03755 -0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="-0.03755 -0 0.0176" rpy="0 0 0"/><geometry><box size="0.0301 0.1 0.225"/></geometry></collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed"><parent link="RR_ankle_roll_link"/><child link="RR_foot"/><origin xyz="-0.0955 -0 0" rpy="0 0 0"/></joint>
</robot>
