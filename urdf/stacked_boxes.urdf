<?xml version="1.0"?>
<!--
  Two stacked boxes pushed along a fence by two pushers (jampin issue 5, item 3).
  World: the floor z = 0 and a fence, the plane y = 0.15 (its face towards -y).
  lower: a 0.4 x 0.3 x 0.2 box of 1 kg on a floating joint; its frame is at the middle of its
    bottom-left edge (x = 0 is its left face, y = 0 its middle, z = 0 its bottom), so its back
    face y = 0.15 lies on the fence.
  upper: a 0.2 x 0.3 x 0.15 box of 0.5 kg on a floating joint, resting on the lower box's top
    face; frame at the middle of its bottom-left edge, back face on the fence too.
  pusher_lower, pusher_upper: massless rods on prismatic joints along (1, 0.3, 0) and (1, 0.1, 0)
    (normalized by the parser); their tips (link origin) start at (0, -0.15, 0.05) and
    (0, -0.08, 0.23) and press the boxes' left faces.
-->
<robot name="stacked_boxes">
  <link name="world">
    <collision name="floor">
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="4 4 0.1"/></geometry>
    </collision>
    <collision name="fence">
      <origin xyz="0 0.2 0.25" rpy="0 0 0"/>
      <geometry><box size="4 0.1 0.5"/></geometry>
    </collision>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.2 0 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0108333" iyy="0.0166667" izz="0.0208333" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="lower_box">
      <origin xyz="0.2 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.4 0.3 0.2"/></geometry>
    </collision>
  </link>
  <joint name="lower_joint" type="floating">
    <parent link="world"/>
    <child link="lower"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.1 0 0.075" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00468750" iyy="0.00260417" izz="0.00541667" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="upper_box">
      <origin xyz="0.1 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.2 0.3 0.15"/></geometry>
    </collision>
  </link>
  <joint name="upper_joint" type="floating">
    <parent link="world"/>
    <child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="pusher_lower">
    <collision name="pusher_lower_rod">
      <origin xyz="-0.25 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.01" length="0.5"/></geometry>
    </collision>
  </link>
  <joint name="pusher_lower_joint" type="prismatic">
    <parent link="world"/>
    <child link="pusher_lower"/>
    <origin xyz="0 -0.15 0.05" rpy="0 0 0"/>
    <axis xyz="1 0.3 0"/>
    <limit lower="-1" upper="2" effort="1000" velocity="10"/>
  </joint>
  <link name="pusher_upper">
    <collision name="pusher_upper_rod">
      <origin xyz="-0.25 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.01" length="0.5"/></geometry>
    </collision>
  </link>
  <joint name="pusher_upper_joint" type="prismatic">
    <parent link="world"/>
    <child link="pusher_upper"/>
    <origin xyz="0 -0.08 0.23" rpy="0 0 0"/>
    <axis xyz="1 0.1 0"/>
    <limit lower="-1" upper="2" effort="1000" velocity="10"/>
  </joint>
</robot>
