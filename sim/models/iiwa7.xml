<!--
  KUKA LBR iiwa 7 R800 for MuJoCo 2.2.2: the plant the controller drives.

  Link frames, joint axes, origins and inertials are exactly those of the lbr_fri_ros2_stack
  URDF as listed in docs/CONVENTIONS.md: every body sits at its joint origin with no rotation at
  q = 0, A4 turns about -y. Inertials are explicit (inertiafromgeom="false"), so geoms carry no
  mass and the link masses are the published ones exactly.

  This file is the robot alone. The build (sim/models/gen_model.py) adds the three cuffs and one
  site per sensing module from proto/cuffs.json, the single description of the cuffs, and writes
  build/gen/sim/iiwa7_cuffs.xml, which is what the plant loads.

  Collision: robot geoms have contype=1 conaffinity=0, the world (floor, obstacles) contype=0
  conaffinity=1, so the robot touches the world but never itself.
  Geom groups: 0 robot visual+collision, 1 active obstacles (the only group the sensor rays see),
  2 floor, 5 unused obstacle slots (no collision, invisible to rays).
-->
<mujoco model="iiwa7_r800">
  <compiler angle="degree" inertiafromgeom="false" autolimits="true"/>
  <!-- 1 kHz control with two 0.5 ms physics substeps (see sim/plant/plant.c). -->
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="200" njmax="500"/>

  <default>
    <!-- Modest joint losses: viscous 0.5 Nm s/rad, Coulomb 0.3 Nm (big joints) / 0.1 Nm (wrist).
         armature stands for the reflected rotor inertia the real drives have (also keeps a stiff
         1 kHz joint impedance on the light wrist links numerically stable). -->
    <joint type="hinge" limited="true" damping="0.5" frictionloss="0.3" armature="0.1"/>
    <geom contype="1" conaffinity="0" group="0" condim="3" friction="0.6 0.005 0.0001"
          rgba="0.85 0.85 0.85 1"/>
    <site size="0.006" rgba="0.1 0.6 1 1"/>
    <default class="wrist">
      <joint frictionloss="0.1" armature="0.05"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3 3 0.05" contype="0" conaffinity="1" group="2"
          rgba="0.4 0.45 0.5 1"/>

    <body name="link0" pos="0 0 0">
      <inertial pos="-0.012857 0 0.069964" mass="4.855658"
                fullinertia="0.017839 0.022294 0.021334 0 0.000781 0"/>
      <geom name="link0_col" type="cylinder" pos="0 0 0.07" size="0.09 0.07"/>

      <body name="link1" pos="0 0 0.1475">
        <inertial pos="0 -0.034819 0.123299" mass="3.394011"
                  fullinertia="0.021383 0.020403 0.007563 0 0 0.003797"/>
        <joint name="A1" axis="0 0 1" range="-170 170"/>
        <geom name="link1_col" type="capsule" fromto="0 0 0.02 0 0 0.19" size="0.07"/>

        <body name="link2" pos="0 -0.0105 0.1925">
          <inertial pos="0 0.039793 0.086944" mass="4.031991"
                    fullinertia="0.031697 0.03008 0.009666 0 0 0.005889"/>
          <joint name="A2" axis="0 1 0" range="-120 120"/>
          <geom name="link2_col" type="capsule" fromto="0 0 0.02 0 0 0.2" size="0.07"/>

          <body name="link3" pos="0 0.0105 0.2075">
            <inertial pos="0 0.034819 0.123299" mass="3.394011"
                      fullinertia="0.021383 0.020403 0.007563 0 0 -0.003797"/>
            <joint name="A3" axis="0 0 1" range="-170 170"/>
            <geom name="link3_col" type="capsule" fromto="0 0 0.02 0 0 0.19" size="0.065"/>

            <body name="link4" pos="0 0.0105 0.1925">
              <inertial pos="0 -0.039793 0.086944" mass="4.031989"
                        fullinertia="0.031695 0.030079 0.009665 0 0 -0.005889"/>
              <joint name="A4" axis="0 -1 0" range="-120 120"/>
              <geom name="link4_col" type="capsule" fromto="0 0 0.02 0 0 0.2" size="0.065"/>

              <body name="link5" pos="0 -0.0105 0.2075">
                <inertial pos="0 -0.029824 0.076267" mass="1.529239"
                          fullinertia="0.008485 0.007136 0.003848 0 0 0.002806"/>
                <joint name="A5" class="wrist" axis="0 0 1" range="-170 170"/>
                <geom name="link5_col" type="capsule" fromto="0 0 0.02 0 -0.03 0.18" size="0.06"/>

                <body name="link6" pos="0 -0.0707 0.1925">
                  <inertial pos="0 0.07102 0.00495" mass="2.403626"
                            fullinertia="0.007067 0.006804 0.004629 0 0 0.000311"/>
                  <joint name="A6" class="wrist" axis="0 1 0" range="-120 120"/>
                  <geom name="link6_col" type="capsule" fromto="0 0 0 0 0.07 0.06" size="0.06"/>

                  <body name="link7" pos="0 0.0707 0.091">
                    <inertial pos="3e-06 -2e-06 0.013782" mass="0.259474"
                              fullinertia="0.000171 0.000171 0.000299 0 0 0"/>
                    <joint name="A7" class="wrist" axis="0 0 1" range="-175 175"/>
                    <geom name="link7_col" type="cylinder" pos="0 0 0.0175" size="0.045 0.0175"/>
                    <!-- Flange frame (docs/CONVENTIONS.md); Cartesian waypoints refer to it. -->
                    <site name="flange" pos="0 0 0.035"/>

                    <!-- The grasped payload, unknown to the controller: 0.25 kg, COM off the axis. -->
                    <body name="payload" pos="0 0 0.035">
                      <inertial pos="0.02 -0.015 0.09" mass="0.25" diaginertia="0.0002 0.0002 0.0001"/>
                      <geom name="payload_col" type="box" pos="0.02 -0.015 0.09" size="0.03 0.03 0.03"
                            rgba="0.9 0.6 0.1 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- Obstacle slots. Scenarios give each used slot its shape, size, material and pose or
         trajectory (sim/plant/plant.c sets geom_type/size/contype/group on reset); mocap bodies,
         so moving obstacles follow their path exactly, unaffected by contact. -->
    <body name="obs0" mocap="true" pos="0 0 -10"><geom name="obs0" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs1" mocap="true" pos="0 0 -10"><geom name="obs1" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs2" mocap="true" pos="0 0 -10"><geom name="obs2" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs3" mocap="true" pos="0 0 -10"><geom name="obs3" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs4" mocap="true" pos="0 0 -10"><geom name="obs4" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs5" mocap="true" pos="0 0 -10"><geom name="obs5" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs6" mocap="true" pos="0 0 -10"><geom name="obs6" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
    <body name="obs7" mocap="true" pos="0 0 -10"><geom name="obs7" type="sphere" size="0.05" contype="0" conaffinity="0" group="5" rgba="0.8 0.3 0.3 0.6"/></body>
  </worldbody>

  <!-- Torque-driven joints; ctrlrange = forcerange = the published torque limits (Nm). -->
  <actuator>
    <motor name="A1" joint="A1" ctrlrange="-176 176" forcerange="-176 176"/>
    <motor name="A2" joint="A2" ctrlrange="-176 176" forcerange="-176 176"/>
    <motor name="A3" joint="A3" ctrlrange="-110 110" forcerange="-110 110"/>
    <motor name="A4" joint="A4" ctrlrange="-110 110" forcerange="-110 110"/>
    <motor name="A5" joint="A5" ctrlrange="-110 110" forcerange="-110 110"/>
    <motor name="A6" joint="A6" ctrlrange="-40 40" forcerange="-40 40"/>
    <motor name="A7" joint="A7" ctrlrange="-40 40" forcerange="-40 40"/>
  </actuator>
</mujoco>
