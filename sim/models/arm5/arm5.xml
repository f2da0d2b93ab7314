<!--
  The paper's planar arm: six joints, five unit links standing straight up from the origin
  (Section IV of the paper). The robot only; scene.xml adds the floor, light, cameras, target
  marker and obstacles.

  Every number here is a constant of sim/pipeline/params.py (one source of truth); tests/test_scene.py
  checks that this file and sim.pipeline.scene.build_scene(PAPER_JOINTS) compile to the same model.
  Where the values come from:
  - Plane: the paper's (x, y) is the world x-z plane; hinges turn about world y with axis
    0 -1 0, so a positive angle is counter-clockwise in the paper's plane (sim/pipeline/setpoints.py).
  - Links: capsules of radius 0.05 (bezier_ik.scenes.PAPER_LINK_RADIUS; the paper gives none),
    mass 1 kg per link unit, inertia of a solid rod of that radius: (3 r^2 + L^2) / 12 = 0.08396
    across, r^2 / 2 = 0.00125 along.
  - Ranges: base +-100 deg (1.7453293 rad), other joints +-170 deg (2.9670597 rad), wide enough
    for the folded poses of targets near the base.
  - Servos (sim.pipeline.params.servo_parameters): joint k is tuned on its own inertia I_k (links k..5
    straight, about joint k, plus armature 0.05): kp = I w^2 and joint damping 2 zeta I w with
    w = 100 rad/s, zeta = 1.5 (overdamped: the coupled chain rings at zeta = 1); force limit
    kp * 0.25 rad. I = 41.72, 21.39, 9.052, 2.718, 0.384 kg m^2.
  - Gravity is compensated on every link (gravcomp="1"), so the servos hold any pose without
    steady-state error.
  - Contacts: no margin or gap (MuJoCo's default 0), so only touching geoms exert forces; near
    misses (closer than sim.pipeline.params.NEAR_MISS_GAP = 0.01) are measured by sim.pipeline.contacts.ContactLog with
    mj_geomDistance. A margin would push the arm away: MuJoCo adds both geoms' margins and gap
    does not lower the pair's includemargin.
-->
<mujoco model="arm5">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast"/>

  <default>
    <default class="arm5">
      <joint axis="0 -1 0" armature="0.05"/>
      <default class="joint1">
        <joint range="-1.7453293 1.7453293" damping="12520"/>
        <position kp="417200" forcerange="-104300 104300" ctrlrange="-1.7453293 1.7453293"/>
      </default>
      <default class="joint2">
        <joint range="-2.9670597 2.9670597" damping="6416"/>
        <position kp="213900" forcerange="-53480 53480" ctrlrange="-2.9670597 2.9670597"/>
      </default>
      <default class="joint3">
        <joint range="-2.9670597 2.9670597" damping="2716"/>
        <position kp="90520" forcerange="-22630 22630" ctrlrange="-2.9670597 2.9670597"/>
      </default>
      <default class="joint4">
        <joint range="-2.9670597 2.9670597" damping="815.4"/>
        <position kp="27180" forcerange="-6795 6795" ctrlrange="-2.9670597 2.9670597"/>
      </default>
      <default class="joint5">
        <joint range="-2.9670597 2.9670597" damping="115.2"/>
        <position kp="3840" forcerange="-960 960" ctrlrange="-2.9670597 2.9670597"/>
      </default>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="collision">
      <geom type="capsule" group="3" density="0"/>
    </default>
  </default>

  <asset>
    <material name="link" rgba="0.82 0.82 0.82 1"/>
  </asset>

  <worldbody>
    <!-- A pedestal from the floor (z = -0.1, see scene.xml) up to the base joint. -->
    <geom name="base" class="visual" type="cylinder" fromto="0 0 -0.1 0 0 0" size="0.08"
        rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0" gravcomp="1">
      <inertial pos="0 0 0.5" mass="1" diaginertia="0.08396 0.08396 0.00125"/>
      <joint name="joint1" class="joint1"/>
      <geom name="link1" class="collision" fromto="0 0 0 0 0 1" size="0.05"/>
      <geom name="link1_visual" class="visual" type="capsule" fromto="0 0 0 0 0 1" size="0.05"
          material="link"/>
      <body name="link2" pos="0 0 1" gravcomp="1">
        <inertial pos="0 0 0.5" mass="1" diaginertia="0.08396 0.08396 0.00125"/>
        <joint name="joint2" class="joint2"/>
        <geom name="link2" class="collision" fromto="0 0 0 0 0 1" size="0.05"/>
        <geom name="link2_visual" class="visual" type="capsule" fromto="0 0 0 0 0 1" size="0.05"
            material="link"/>
        <body name="link3" pos="0 0 1" gravcomp="1">
          <inertial pos="0 0 0.5" mass="1" diaginertia="0.08396 0.08396 0.00125"/>
          <joint name="joint3" class="joint3"/>
          <geom name="link3" class="collision" fromto="0 0 0 0 0 1" size="0.05"/>
          <geom name="link3_visual" class="visual" type="capsule" fromto="0 0 0 0 0 1"
              size="0.05" material="link"/>
          <body name="link4" pos="0 0 1" gravcomp="1">
            <inertial pos="0 0 0.5" mass="1" diaginertia="0.08396 0.08396 0.00125"/>
            <joint name="joint4" class="joint4"/>
            <geom name="link4" class="collision" fromto="0 0 0 0 0 1" size="0.05"/>
            <geom name="link4_visual" class="visual" type="capsule" fromto="0 0 0 0 0 1"
                size="0.05" material="link"/>
            <body name="link5" pos="0 0 1" gravcomp="1">
              <inertial pos="0 0 0.5" mass="1" diaginertia="0.08396 0.08396 0.00125"/>
              <joint name="joint5" class="joint5"/>
              <geom name="link5" class="collision" fromto="0 0 0 0 0 1" size="0.05"/>
              <geom name="link5_visual" class="visual" type="capsule" fromto="0 0 0 0 0 1"
                  size="0.05" material="link"/>
              <site name="tip" pos="0 0 1" size="0.025"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="joint1" joint="joint1" class="joint1"/>
    <position name="joint2" joint="joint2" class="joint2"/>
    <position name="joint3" joint="joint3" class="joint3"/>
    <position name="joint4" joint="joint4" class="joint4"/>
    <position name="joint5" joint="joint5" class="joint5"/>
  </actuator>

  <keyframe>
    <!-- Straight up: the paper's initial pose. -->
    <key name="home" qpos="0 0 0 0 0" ctrl="0 0 0 0 0"/>
  </keyframe>
</mujoco>
