<!--
  The paper's arm in its world: floor, light, cameras, target marker and the two round
  obstacles of the paper's Fig. 10 b) (centres (1.5, 3.9) and (1.7, 3.5); radius 0.1,
  bezier_ik.scenes.PAPER_OBSTACLE_RADIUS, since the paper gives none), target (2, 4).
  sim.pipeline.scene.build_scene(PAPER_JOINTS, PAPER_OBSTACLE_SCENES[1].obstacles, target=(2, 4))
  builds the same scene (tests/test_scene.py checks it).

  The paper's point (x, y) is the world point (x, 0, y). A round obstacle is a capsule lying
  across the plane (axis along world y, half length 0.25), so that its section in the arm's
  plane is exactly the solver's disc. The floor is 0.05 below a link lying on the paper's
  x axis (z = -(link radius + 0.05) = -0.1), so targets at paper y = 0 are reachable without
  touching it. Geoms have no contact margin: only touching geoms exert forces (near misses are
  measured by sim.pipeline.contacts.ContactLog). The gradient skybox is small (64 px wide): it is a smooth gradient.
-->
<mujoco model="arm5_scene">
  <include file="arm5.xml"/>

  <statistic center="1.5 0 2.5" extent="6"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <default>
    <default class="obstacle">
      <geom type="capsule" group="1" rgba="0.85 0.35 0.2 1" density="0"/>
    </default>
  </default>

  <asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0"
        width="64" height="384"/>
    <texture name="groundplane" type="2d" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
        rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
        reflectance="0"/>
  </asset>

  <worldbody>
    <light name="top" pos="0 -1 10" dir="0 0.5 -1" directional="true"/>
    <!-- side: along +y at the arm's plane; overview: front left, above (sim.pipeline.params.camera_poses). -->
    <camera name="side" pos="1.5 -8.5 2.5" xyaxes="1 0 0 0 0 1"/>
    <camera name="overview" pos="-3 -7.5 6.5" xyaxes="0.8575 -0.5145 0 0.214 0.3566 0.9094"/>
    <!-- The floor is a wide box whose top face is the surface (z = -0.1): it looks and collides
         like a plane, but an infinite plane is 40 000 quads to draw in software GL. -->
    <geom name="floor" type="box" size="20 20 0.05" pos="0 0 -0.15" material="groundplane"/>
    <!-- Each obstacle is a static body with one capsule at its origin, so that
         sim.pipeline.index.set_obstacles can move it in place. quat turns the capsule's axis to world y. -->
    <body name="obstacle0" pos="1.5 0 3.9" quat="0.70710678 -0.70710678 0 0">
      <geom name="obstacle0" class="obstacle" size="0.1 0.25"/>
    </body>
    <body name="obstacle1" pos="1.7 0 3.5" quat="0.70710678 -0.70710678 0 0">
      <geom name="obstacle1" class="obstacle" size="0.1 0.25"/>
    </body>
    <body name="target" pos="2 0 4" mocap="true">
      <site name="target" type="sphere" size="0.06" rgba="0.1 0.8 0.2 0.6"/>
    </body>
  </worldbody>
</mujoco>
