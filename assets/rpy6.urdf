<?xml version="1.0"?>
<!--
  dynimp: the RPY-type 6-DOF arm of Hosoyama & Huang (2026), Table 3.

  Joint axes z, x, x, z, x, y; every link extends along its own +z by L_i and
  joint i+1 sits at the tip of link i; with all joints at zero the arm points
  straight up. Lengths and masses are the paper's.

  Project choices (the paper gives none of these):
  - Each link is a solid cylinder of radius r = (0.05, 0.04, 0.04, 0.035,
    0.035, 0.03) m with its centre of mass at mid-length:
    Ixx = Iyy = m (3 r^2 + L^2) / 12, Izz = m r^2 / 2 (about the CoM, link axes).
    Link 6 (0.900 kg) includes the force/torque sensor and the eraser.
  - Limits: +-pi rad on every joint; velocity 3 rad/s; effort 60 N m
    (joints 1-3) and 20 N m (joints 4-6).
  - Joint friction (<dynamics>): viscous D = 0.05 / 0.02 N m s/rad and dry
    N = 0.02 / 0.01 N m (joints 1-3 / 4-6).
  - The frame `tool` is the centre of the eraser's contact face at the tip of
    link 6: tool +y = link 6's +z (the pad's outward normal, the pressing
    direction), tool x = link 6's x (the 4 cm side, the wiping direction),
    tool z = the 12 cm side. In the wiping posture the tool axes equal the
    world axes.
  - Collision geometry (<collision>, checked against every surface each
    physics step; a link inside one is a health problem, never a force):
    the visual cylinders, except link 6's, which stops 5 mm short of the pad
    face with a 2 cm radius (the pad's contact is the paper's law). The pad
    (link `tool`) has none.
-->
<robot name="rpy6">
  <link name="base_link">
    <visual><geometry><cylinder radius="0.08" length="0.02"/></geometry></visual>
    <collision><geometry><cylinder radius="0.08" length="0.02"/></geometry></collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="60" velocity="3.0"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.0875" rpy="0 0 0"/>
      <mass value="2.717"/>
      <inertia ixx="0.00863213542" ixy="0" ixz="0" iyy="0.00863213542" iyz="0" izz="0.00339625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.175"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.175"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.175" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="60" velocity="3.0"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.231"/>
      <inertia ixx="0.00459573333" ixy="0" ixz="0" iyy="0.00459573333" iyz="0" izz="0.0009848"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="60" velocity="3.0"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="1.498"/>
      <inertia ixx="0.0046438" ixy="0" ixz="0" iyy="0.0046438" iyz="0" izz="0.0011984"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.18"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.18" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="3.0"/>
    <dynamics damping="0.02" friction="0.01"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <mass value="0.821"/>
      <inertia ixx="0.001005725" ixy="0" ixz="0" iyy="0.001005725" iyz="0" izz="0.0005028625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.105"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.105"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.105" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="3.0"/>
    <dynamics damping="0.02" friction="0.01"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.807"/>
      <inertia ixx="0.00057666875" ixy="0" ixz="0" iyy="0.00057666875" iyz="0" izz="0.0004942875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.07"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="3.0"/>
    <dynamics damping="0.02" friction="0.01"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.087" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0024732" ixy="0" ixz="0" iyy="0.0024732" iyz="0" izz="0.000405"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.087" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.174"/></geometry>
    </visual>
    <!-- Shorter and thinner than the visual: it stops 5 mm short of the pad
         face (z = 0.169 m) with a 2 cm radius, because the pad's own contact
         is the paper's 35-point law, not this shape. -->
    <collision>
      <origin xyz="0 0 0.0845" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.169"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.174" rpy="1.5707963267948966 0 0"/>
  </joint>
  <!-- The eraser pad (4 cm along tool x, 12 cm along tool z, 1 cm thick),
       its contact face in the tool frame's x-z plane. -->
  <link name="tool">
    <visual>
      <origin xyz="0 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.01 0.12"/></geometry>
    </visual>
  </link>
</robot>
