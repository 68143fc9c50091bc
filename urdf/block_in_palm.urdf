<?xml version="1.0"?>
<!--
  The block-in-palm system of the paper's §4.1 (Figure 2), in the world xy plane.
  Palm: the fixed world, its surface the line y = 0.
  Finger: a thin stick on a revolute joint about z whose axis is on the palm surface at the
    origin; its local x axis runs along the stick and its clockwise-side face is the plane y = 0
    of the finger frame. Massless (the paper assumes g_man = 0).
  Block: 2 (beta) x 1 (alpha), mass 1, on a planar joint; the block frame's origin is its
    bottom-left corner, so the planar coordinates (x, y) are that corner's position.
  Depth along z is 0.2 for the collision geometry. Gravity is along -y (set by the scene).
-->
<robot name="block_in_palm">
  <link name="world">
    <collision name="palm">
      <origin xyz="0 -0.05 0" rpy="0 0 0"/>
      <geometry><box size="10 0.1 0.2"/></geometry>
    </collision>
  </link>
  <link name="finger">
    <collision name="finger_stick">
      <origin xyz="1.5 0.025 0" rpy="0 0 0"/>
      <geometry><box size="3 0.05 0.2"/></geometry>
    </collision>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="world"/>
    <child link="finger"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>
  <link name="block">
    <inertial>
      <origin xyz="1 0.5 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0866667" iyy="0.3366667" izz="0.4166667" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="block_box">
      <origin xyz="1 0.5 0" rpy="0 0 0"/>
      <geometry><box size="2 1 0.2"/></geometry>
    </collision>
  </link>
  <joint name="block_planar" type="planar">
    <parent link="world"/>
    <child link="block"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
