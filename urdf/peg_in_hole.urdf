<?xml version="1.0"?>
<!--
  The planar peg-in-hole system of the paper's §4.2 (Figure 3), in the world xy plane.
  Hole: the fixed world; its walls are the lines x = +-D/2 below the mouth y = 0 (D is a
  parameter of jampin.scenes.peg_in_hole, so the walls are contacts, not geometry here).
  Manipulator: a prismatic joint along world x (peg_x, effort-controlled), a prismatic joint
    along world y (peg_y, position-controlled, moving down) and a revolute joint about z
    (peg_rotation, effort-controlled) whose axis passes through the compliance centre.
  Peg: fixed to the last link; the frame "peg" is at the compliance centre with its y axis
    along the peg axis (upwards at zero tilt). The peg's width and the height of the
    compliance centre above the bottom face are scene parameters, so the contact vertices and
    faces are placed in code in this frame. All links are massless (the scene can set the
    peg's mass); gravity is along -y.
-->
<robot name="peg_in_hole">
  <link name="world"/>
  <link name="x_slide"/>
  <link name="y_slide"/>
  <link name="peg"/>
  <joint name="peg_x" type="prismatic">
    <parent link="world"/>
    <child link="x_slide"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="10"/>
  </joint>
  <joint name="peg_y" type="prismatic">
    <parent link="x_slide"/>
    <child link="y_slide"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="10"/>
  </joint>
  <joint name="peg_rotation" type="revolute">
    <parent link="y_slide"/>
    <child link="peg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="1000" velocity="10"/>
  </joint>
</robot>
