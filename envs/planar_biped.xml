<!--
  PlanarBiped: Gymnasium's Box2D BipedalWalker-v3 rebuilt in MuJoCo.

  Units are Box2D world units (pixels / SCALE, SCALE = 30), so every constant below is one of
  bipedal_walker.py's divided by 30. The walker moves in the x-z plane: x forward, z up. Every
  hinge turns about -y, which makes a positive angle counter-clockwise as seen from the camera,
  the same sign as Box2D's angles.

  Masses are what Box2D's densities give the 2-D shapes (hull 5.0 per unit area, legs 1.0); the
  y-thickness of the shapes is only for looks, since a box's or prism's inertia about y does not
  depend on it.

  The terrain is not in this file: bipedal_mj.model adds a window of mocap "tiles" (class
  "terrain"), boxes that the env moves under the walker as it walks, so that collision and lidar
  only ever see the ground segments near it.
-->
<mujoco model="planar_biped">
  <compiler angle="radian" autolimits="true"/>

  <!-- 50 control steps a second; the env sets timestep = 0.02 / frame_skip. implicitfast keeps
       the stiff velocity servos (kv 1000) stable at that step. -->
  <option timestep="0.004" gravity="0 0 -10" integrator="implicitfast" cone="pyramidal"/>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.55 0.55 0.55" specular="0 0 0"/>
  </visual>

  <asset>
    <!-- HULL_POLY = (-30, 9) (6, 9) (34, 1) (34, -8) (-30, -8), / 30, extruded in y. -->
    <mesh name="hull" vertex="
      -1.0 -0.15  0.3      0.2 -0.15  0.3      1.1333 -0.15  0.0333
       1.1333 -0.15 -0.2667 -1.0 -0.15 -0.2667
      -1.0  0.15  0.3      0.2  0.15  0.3      1.1333  0.15  0.0333
       1.1333  0.15 -0.2667 -1.0  0.15 -0.2667"/>
    <material name="hull" rgba="0.5 0.2 0.9 1"/>
    <material name="leg_1" rgba="0.7 0.4 0.6 1"/>  <!-- Box2D: (178, 101, 152) -->
    <material name="leg_2" rgba="0.5 0.2 0.4 1"/>  <!-- Box2D: (128, 51, 102) -->
    <material name="grass" rgba="0.3 0.9 0.3 1"/>
    <material name="soil" rgba="0.4 0.6 0.3 1"/>
    <material name="obstacle" rgba="0.95 0.95 0.95 1"/>
  </asset>

  <default>
    <!-- Box2D: restitution 0, parts collide with the ground only (contype 1 meets conaffinity 1
         of the terrain, never another part). margin 0.015 stands in for Box2D's contact skin:
         its polygons carry radius 0.01 each and rest 0.005 into it. Box2D's contacts are rigid;
         timeconst 0.01 (2.5 substeps) is as stiff as stays stable, and a softer 0.02 let the
         feet land 0.024 further forward than Box2D's under its heuristic walker. -->
    <default class="walker">
      <geom contype="1" conaffinity="0" condim="3" margin="0.015" group="2" friction="0.707"
            solref="0.01 1" solimp="0.9 0.95 0.001"/>
      <joint armature="0" damping="0"/>
      <!-- Box2D's motor: target speed sign(a) * SPEED, torque limit 80 |a|. The env writes both
           each control step; the large gain makes the servo as stiff as Box2D's motor solver. -->
      <velocity kv="1000" forcerange="-80 80"/>
      <default class="upper_leg">
        <!-- LEG_W x LEG_H = 8 x 34 px, density 1.0 -> mass 0.30222 -->
        <geom type="box" size="0.13333 0.08 0.56667" pos="0 0 -0.56667" mass="0.302222"/>
      </default>
      <default class="lower_leg">
        <!-- 0.8 LEG_W x LEG_H, density 1.0 -> mass 0.24178 -->
        <geom type="box" size="0.10667 0.07 0.56667" pos="0 0 -0.56667" mass="0.241778"/>
      </default>
      <!-- Box2D's joint limits, as the joint reports them (its angle minus its reference). -->
      <default class="hip">
        <joint type="hinge" axis="0 -1 0" range="-0.8 1.1"/>
      </default>
      <default class="knee">
        <joint type="hinge" axis="0 -1 0" range="-1.6 -0.1"/>
      </default>
    </default>
    <!-- Box2D mixes friction as sqrt(f1 f2): legs 0.2 on terrain 2.5 give 0.707, the hull 0.1
         gives 0.5. MuJoCo takes the larger of the two, so the terrain carries the smaller value. -->
    <default class="terrain">
      <geom type="box" contype="0" conaffinity="1" condim="3" group="1" friction="0.5"
            material="grass"/>
    </default>
  </default>

  <worldbody>
    <!-- Lit by the headlight alone, so the flat side view shows flat colours. -->
    <!-- Follows the hull along the course like Box2D's scrolling view (the env moves it). -->
    <camera name="side" mode="fixed" projection="orthographic" fovy="13.3333"
            pos="10 -30 6.6667" xyaxes="1 0 0 0 0 1"/>

    <!-- Hull frame origin = Box2D's hull.position (the polygon origin, not the centre of mass). -->
    <body name="hull" pos="4.6667 0 5.6">
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_z" type="slide" axis="0 0 1"/>
      <joint name="root_pitch" type="hinge" axis="0 -1 0"/>
      <!-- area 1.08444 x density 5.0 -->
      <geom name="hull" class="walker" type="mesh" mesh="hull" mass="5.422222" friction="0.5"
            material="hull"/>

      <!-- Legs hang from (0, LEG_DOWN). Box2D spawns leg 1 at -0.05 rad and leg 2 at +0.05 and
           takes those as the hips' zero, so the bodies carry that turn and the hinge reads 0. -->
      <body name="upper_leg_1" childclass="walker" pos="0 -0.09 -0.26667" axisangle="0 -1 0 -0.05">
        <joint name="hip_1" class="hip"/>
        <geom name="upper_leg_1" class="upper_leg" material="leg_1"/>
        <body name="lower_leg_1" pos="0 0 -1.13333">
          <joint name="knee_1" class="knee"/>
          <geom name="lower_leg_1" class="lower_leg" material="leg_1"/>
        </body>
      </body>
      <body name="upper_leg_2" childclass="walker" pos="0 0.09 -0.26667" axisangle="0 -1 0 0.05">
        <joint name="hip_2" class="hip"/>
        <geom name="upper_leg_2" class="upper_leg" material="leg_2"/>
        <body name="lower_leg_2" pos="0 0 -1.13333">
          <joint name="knee_2" class="knee"/>
          <geom name="lower_leg_2" class="lower_leg" material="leg_2"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- Action order of BipedalWalker-v3: hip 1, knee 1, hip 2, knee 2. -->
  <actuator>
    <velocity name="hip_1" class="walker" joint="hip_1"/>
    <velocity name="knee_1" class="walker" joint="knee_1"/>
    <velocity name="hip_2" class="walker" joint="hip_2"/>
    <velocity name="knee_2" class="walker" joint="knee_2"/>
  </actuator>

  <!-- The hull's contact count, for the fall check at every substep. The walker touches nothing
       but the ground, so any contact is with it. -->
  <sensor>
    <contact name="hull_contact" body1="hull" data="found"/>
  </sensor>
</mujoco>
