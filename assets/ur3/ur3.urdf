<?xml version="1.0"?>
<!-- UR3 written for this project from Universal Robots' published dimensions (DH: d1 0.1519,
     a2 0.24365, a3 0.21325, d4 0.11235, d5 0.08535, d6 0.0819). Frames and link names follow
     ROS ur_description; all geometry is our own primitives, identical for visual and collision.
     End-effector: a D435i-sized camera (90 x 25 x 25 mm) in the palm of a two-finger gripper.
     camera_optical_frame: OpenCV axes (x right, y down, z forward) = tool0 axes, 31 mm along
     tool0 z. tcp: on the optical axis, 90 mm along tool0 z (59 mm in front of the lens). -->
<robot name="ur3">
  <link name="base_link">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="base_link_0"><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.064" length="0.1"/></geometry><material name="base_link_mat"><color rgba="0.7 0.7 0.7 1"/></material></visual>
    <collision name="base_link_0"><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.064" length="0.1"/></geometry></collision>
  </link>
  <link name="shoulder_link">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="shoulder_link_0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.11"/></geometry><material name="shoulder_link_mat"><color rgba="0.35 0.55 0.8 1"/></material></visual>
    <collision name="shoulder_link_0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.11"/></geometry></collision>
    <visual name="shoulder_link_1"><origin xyz="0 0.04 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry><material name="shoulder_link_mat"><color rgba="0.35 0.55 0.8 1"/></material></visual>
    <collision name="shoulder_link_1"><origin xyz="0 0.04 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry></collision>
  </link>
  <link name="upper_arm_link">
    <inertial><mass value="3.42"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="upper_arm_link_0"><origin xyz="0 -0.005 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry><material name="upper_arm_link_mat"><color rgba="0.75 0.75 0.75 1"/></material></visual>
    <collision name="upper_arm_link_0"><origin xyz="0 -0.005 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry></collision>
    <visual name="upper_arm_link_1"><origin xyz="0 0 0.122" rpy="0 0 0"/><geometry><cylinder radius="0.033" length="0.16"/></geometry><material name="upper_arm_link_mat"><color rgba="0.75 0.75 0.75 1"/></material></visual>
    <collision name="upper_arm_link_1"><origin xyz="0 0 0.122" rpy="0 0 0"/><geometry><cylinder radius="0.033" length="0.16"/></geometry></collision>
    <visual name="upper_arm_link_2"><origin xyz="0 -0.0075 0.24365" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.075"/></geometry><material name="upper_arm_link_mat"><color rgba="0.75 0.75 0.75 1"/></material></visual>
    <collision name="upper_arm_link_2"><origin xyz="0 -0.0075 0.24365" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.075"/></geometry></collision>
  </link>
  <link name="forearm_link">
    <inertial><mass value="1.26"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="forearm_link_0"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.038" length="0.07"/></geometry><material name="forearm_link_mat"><color rgba="0.35 0.55 0.8 1"/></material></visual>
    <collision name="forearm_link_0"><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.038" length="0.07"/></geometry></collision>
    <visual name="forearm_link_1"><origin xyz="0 0 0.1066" rpy="0 0 0"/><geometry><cylinder radius="0.027" length="0.15"/></geometry><material name="forearm_link_mat"><color rgba="0.35 0.55 0.8 1"/></material></visual>
    <collision name="forearm_link_1"><origin xyz="0 0 0.1066" rpy="0 0 0"/><geometry><cylinder radius="0.027" length="0.15"/></geometry></collision>
  </link>
  <link name="wrist_1_link">
    <inertial><mass value="0.8"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="wrist_1_link_0"><origin xyz="0 0.015 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.032" length="0.09"/></geometry><material name="wrist_1_link_mat"><color rgba="0.75 0.75 0.75 1"/></material></visual>
    <collision name="wrist_1_link_0"><origin xyz="0 0.015 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.032" length="0.09"/></geometry></collision>
  </link>
  <link name="wrist_2_link">
    <inertial><mass value="0.8"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="wrist_2_link_0"><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.032" length="0.09"/></geometry><material name="wrist_2_link_mat"><color rgba="0.35 0.55 0.8 1"/></material></visual>
    <collision name="wrist_2_link_0"><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.032" length="0.09"/></geometry></collision>
  </link>
  <link name="wrist_3_link">
    <inertial><mass value="0.35"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="wrist_3_link_0"><origin xyz="0 0.02595 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.032" length="0.1119"/></geometry><material name="wrist_3_link_mat"><color rgba="0.75 0.75 0.75 1"/></material></visual>
    <collision name="wrist_3_link_0"><origin xyz="0 0.02595 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.032" length="0.1119"/></geometry></collision>
  </link>
  <link name="gripper_link">
    <inertial><mass value="0.3"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="gripper_link_0"><origin xyz="0 0 0.003" rpy="0 0 0"/><geometry><box size="0.14 0.04 0.006"/></geometry><material name="gripper_link_mat"><color rgba="0.2 0.2 0.2 1"/></material></visual>
    <collision name="gripper_link_0"><origin xyz="0 0 0.003" rpy="0 0 0"/><geometry><box size="0.14 0.04 0.006"/></geometry></collision>
    <visual name="gripper_link_1"><origin xyz="0.062 0 0.061" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.11"/></geometry><material name="gripper_link_mat"><color rgba="0.2 0.2 0.2 1"/></material></visual>
    <collision name="gripper_link_1"><origin xyz="0.062 0 0.061" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.11"/></geometry></collision>
    <visual name="gripper_link_2"><origin xyz="-0.062 0 0.061" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.11"/></geometry><material name="gripper_link_mat"><color rgba="0.2 0.2 0.2 1"/></material></visual>
    <collision name="gripper_link_2"><origin xyz="-0.062 0 0.061" rpy="0 0 0"/><geometry><box size="0.008 0.02 0.11"/></geometry></collision>
  </link>
  <link name="camera_link">
    <inertial><mass value="0.072"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual name="camera_link_0"><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><box size="0.09 0.025 0.025"/></geometry><material name="camera_link_mat"><color rgba="0.1 0.1 0.12 1"/></material></visual>
    <collision name="camera_link_0"><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><box size="0.09 0.025 0.025"/></geometry></collision>
  </link>
  <link name="tool0"/>
  <link name="camera_optical_frame"/>
  <link name="tcp"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/><origin xyz="0 0 0.1519" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/><origin xyz="0 0.1198 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/><origin xyz="0 -0.0925 0.24365" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3.141592653589793" upper="3.141592653589793" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/><origin xyz="0 0 0.21325" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="12" velocity="6.283185307179586"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/><origin xyz="0 0.08505 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="12" velocity="6.283185307179586"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/><origin xyz="0 0 0.08535" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-6.283185307179586" upper="6.283185307179586" effort="12" velocity="6.283185307179586"/>
  </joint>
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/><origin xyz="0 0.0819 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <joint name="tool0-gripper_fixed_joint" type="fixed">
    <parent link="tool0"/><child link="gripper_link"/><origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="tool0-camera_fixed_joint" type="fixed">
    <parent link="tool0"/><child link="camera_link"/><origin xyz="0 0 0.006" rpy="0 0 0"/>
  </joint>
  <joint name="camera_link-optical_fixed_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_optical_frame"/><origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <joint name="tool0-tcp_fixed_joint" type="fixed">
    <parent link="tool0"/><child link="tcp"/><origin xyz="0 0 0.09" rpy="0 0 0"/>
  </joint>
</robot>
