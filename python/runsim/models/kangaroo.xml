<!--
  kangaroo.xml: a Kangaroo-like biped built from primitive shapes (runsim's own model).

  Source of every number: /work/shared/kangaroo.md (public facts about PAL Robotics' Kangaroo).
  PAL's own MJCF needs mesh files we cannot ship, so this file is written from scratch.

  Structure (per leg X = l/r, right mirrors left in y):
    base (free) -> leg_X_1 (hip yaw, z) -> leg_X_2 (hip pitch, y) -> leg_X_3 (hip roll, x)
      -> leg_X_length (prismatic leg length, slide pointing down) -> leg_X_4 (ankle pitch, y)
      -> leg_X_5 (foot, ankle roll)
    leg_X_3 -> leg_X_femur (passive, y) -> leg_X_knee (passive, -y); the shank end is tied to the
    ankle-pitch body's origin by a `connect` equality (site1/site2), closing the linkage.

  The model against the facts: each fact adopted with its measured effect, and the deviations kept
  (docs/mujoco_run.md, "Model against the public facts", has the table):
  * Ankle pitch as PAL's (kangaroo.md): the joint's coordinate is PAL's, the sole is level at
    ankle pitch 0.34 rad and the range is PAL's +-42.5 deg about PAL's zero, i.e. -1.08 .. +0.40
    rad about the level sole. Written with the MJCF joint `ref` = 0.34: the foot body's frame
    (leg_X_5, its sites and the sole) is level at q = ref, so qpos0 and every pose built from it
    (runsim.robot.standing_qpos) carry the 0.34 rad offset. Measured effect on the 20 s, 0.5 m/s
    run: none (bit-identical; the run uses -0.44 .. +0.17 rad about the level sole).
  * Ankle-roll axis as PAL's (kangaroo.md): (-0.9397, 0, 0.3420), i.e. (-cos 20 deg, 0, sin 20 deg),
    in PAL's foot frame, the ankle-pitch body's frame at PAL's zero pitch. Our foot frame is level
    at the pitch ref 0.34 rad (above), i.e. PAL's frame turned by R_y(-0.34), so the axis written
    here is R_y(0.34) (-0.9397, 0, 0.3420) = (-0.771840, 0, 0.635816): at a level sole the roll axis
    points backward and up at 39.5 deg (the fact's 20 deg plus the 19.5 deg pitch offset), in world
    coordinates (-0.9397, 0, 0.3420) at PAL's zero pitch (test_model checks d.xaxis). The sign is
    PAL's (positive roll turns the sole about -x). The sign of the fact's z component is taken
    literally; read with the opposite sign the axis would run along the sole (0.5 deg off level).
    Measured effect (20 s, 0.5 m/s run, after the pitch ref): converged 2.0 s, steady adjustment
    1.59 mm (1.65), touch-down height error 0.80 mm (1.00), max torso tilt 7.1 deg (7.8); the
    along-the-sole reading: 1.64 mm, 0.99 mm, 7.8 deg.
  * The collision sole is PAL's sole box, 0.24 x 0.09 x 0.016 m, centred 0.012 m ahead of the
    ankle with its bottom 0.042 m below the ankle axis. The controller's contact rectangle is the
    thesis's 0.21 x 0.09 m (kangaroo.md), the four corner sites foot_X_c1..c4 on the sole's bottom
    plane, 15 mm inside the box's toe and heel edges (the WBC reads its corners from these sites,
    runsim.robot.wbc_model_arguments and KangarooPlant::wbc_model): MuJoCo's box-plane contacts
    sit at the box's corners, so the simulated support is 3 cm longer than the controller assumes
    (a margin, as on the real robot). Measured effect (20 s, 0.5 m/s run, after the ankle axis):
    converged 2.0 s, steady adjustment 1.60 mm (1.59), touch-down height error 0.76 mm (0.80).
    Deviation kept: PAL gives the centre offset (0.012, 0, -0.032) in its pitched foot frame,
    which in our level frame would put the centre 0.7 mm (not 12 mm) ahead of the ankle at the
    same 0.042 m depth; we keep 0.012 (see docs/mujoco_run.md, "Model against the public facts").
  * Joint damping as PAL's: 6 (N m s/rad, N s/m) on every joint, actuated and passive; the free
    joint has none (no fake drag, as kangaroo.md says). It enters the controller's h through
    qfrc_passive. Measured effect (20 s, 0.5 m/s run, after the contact; before: 0.5 actuated /
    0.1 passive): converged 2.0 s, steady adjustment 1.70 mm (1.66), touch-down height error
    0.91 mm (0.75).
  * Deviation kept: no frictionloss (PAL: 1 on every joint). Frictionloss is a non-smooth
    constraint force that the controller does not model (it is not in qfrc_passive, so not in
    h). Measured with frictionloss 1 on every joint besides the damping above: converged only at
    2.5 s and a steady adjustment of 3.8 mm (targets 2 s, 2.5 mm), so it stays out; the fix is a
    friction feed-forward in the controller (docs/mujoco_run.md, "Model against the public facts").
  * Armature 0.01 kg m^2 (revolute) / 0.01 kg (prismatic) on the actuated joints: a plausible
    reflected rotor inertia (not in the facts) that keeps the light ankle/hip links well
    conditioned at a 1 ms step.
  * Link inertias come from the primitive shapes at the given masses (the facts give only the
    torso's inertia); the torso's inertial element is the fact table's, verbatim.
  * Only the soles and, for fall detection, the torso and the legs collide, and only with the
    floor: soles contype 2 conaffinity 0 (the sole/floor contact the controller stands on);
    torso, pelvis, hips, thighs, leg-length rods, femurs and knees class "body" (contype 4
    conaffinity 0); floor contype 0 conaffinity 6. No self-collision, as in a controller test
    bench; a body geom touching the floor is a fall (runsim.mujoco_run.FallConfig.body_contact).
    The small joint spheres at the hips and ankles do not collide (an ankle sits 4 cm above the
    sole's bottom and would touch the floor in a normal step's heel strike).
  * Simulation: timestep 1 ms (the thesis's 1 kHz; PAL uses 0.5 ms: runsim.robot.load_model
    takes the timestep and wbc_sim runs n substeps per control tick), implicitfast integrator,
    Newton solver, 50 iterations, tolerance 1e-10, pyramidal cone, dense Jacobians (as PAL).
  * Contact softness: solref (0.004, 1), solimp (0.95, 0.99, 0.001): stiffer than MuJoCo's
    default so that the stance feet are nearly rigid (see tests/python/test_wbc_dynamics.py for
    what this means for the dynamics-consistency tolerance). PAL's contact parameters are not in
    the facts; this is our choice. MuJoCo averages the two geoms' solref/solimp, so the floor
    carries the same values as the soles (before, the floor had MuJoCo's default (0.02, 1) and the
    effective contact was (0.012, 1), (0.925, 0.97, 0.001)). Measured effect (20 s, 0.5 m/s run,
    after the sole box): penetration of the sole box's lowest corner max 2.4 mm (before 6.8 mm),
    of the sole centre median 0.08 mm in stance (before 0.63 mm); converged 2.0 s, steady
    adjustment 1.66 mm (1.60), touch-down height error 0.75 mm (0.76). The connect equality uses
    PAL's solref (0.002, 1) with solimp (0.99, 0.999, 0.001).
  * Deviation kept: the joint speed limits (3.87 rad/s revolute, 10 m/s prismatic) are not
    modelled: MuJoCo has no joint velocity limit and the facts give no torque-speed curve. The
    default run's ankles exceed 3.87 rad/s in short spikes (peak 9.4 rad/s, 0.1-0.7 % of the
    ticks), the hips stay below (docs/mujoco_run.md). Joint-limit stops keep MuJoCo's default
    softness (the legs go up to 7 mm past 0.714 m at z_TD,des = 0.83 m).
-->
<mujoco model="kangaroo_runsim">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" solver="Newton" iterations="50"
          tolerance="1e-10" cone="pyramidal" jacobian="dense"/>

  <default>
    <joint damping="6" armature="0.01"/>
    <geom contype="0" conaffinity="0" rgba="0.75 0.75 0.78 1" density="0"/>
    <default class="passive">
      <joint damping="6" armature="0"/>
    </default>
    <default class="sole">
      <geom type="box" contype="2" conaffinity="0" condim="3" friction="1 0.005 0.0001"
            solref="0.004 1" solimp="0.95 0.99 0.001" rgba="0.2 0.2 0.25 1"/>
    </default>
    <default class="body">
      <geom contype="4" conaffinity="0" condim="3"/>
    </default>
    <default class="corner">
      <site size="0.006" rgba="1 0.3 0.1 1" group="4"/>
    </default>
  </default>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.36 0.42" rgb2="0.24 0.27 0.32"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.85" rgb2="0.1 0.1 0.15"
             width="256" height="256"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0" conaffinity="6"
          condim="3" friction="1 0.005 0.0001" solref="0.004 1" solimp="0.95 0.99 0.001"/>

    <body name="base" pos="0 0 0.933">
      <freejoint name="root"/>
      <!-- torso: the fact table's mass, CoM and inertia -->
      <inertial pos="-0.0705 0.0017 0.1635" mass="16.768"
                fullinertia="0.5087 0.4673 0.1975 1.3e-4 2.6e-4 0.0256"/>
      <geom name="torso" class="body" type="box" pos="-0.06 0 0.19" size="0.11 0.14 0.26" rgba="0.85 0.45 0.15 1"/>
      <geom name="pelvis" class="body" type="box" pos="-0.02 0 -0.03" size="0.07 0.13 0.04"/>
      <site name="torso" pos="0 0 0" size="0.01"/>

      <!-- ================= left leg ================= -->
      <body name="leg_l_1" pos="-0.01602 0.08 -0.0585">
        <joint name="hip_yaw_l" type="hinge" axis="0 0 1" range="-0.261799 0.698132"/>
        <geom class="body" type="capsule" fromto="0 0 0 0 0 -0.08" size="0.04" mass="2.895"/>
        <body name="leg_l_2" pos="0.015024 0 -0.0925">
          <joint name="hip_pitch_l" type="hinge" axis="0 1 0" range="-0.741765 0.741765"/>
          <geom type="sphere" size="0.03" mass="0.0905"/>
          <body name="leg_l_3">
            <joint name="hip_roll_l" type="hinge" axis="1 0 0" range="-0.471239 0.471239"/>
            <geom class="body" type="capsule" fromto="0 0 0 0 0.0669 -0.09" size="0.045" mass="3.452"/>
            <body name="leg_l_length" pos="0 0.0669 -0.09" quat="0 0 1 0">
              <joint name="leg_length_l" type="slide" axis="0 0 1" range="0.132 0.714"/>
              <geom class="body" type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" mass="0.1"/>
              <body name="leg_l_4" quat="0 0 1 0">
                <joint name="ankle_pitch_l" type="hinge" axis="0 1 0" range="-0.741765 0.741765" ref="0.34"/>
                <geom type="sphere" size="0.022" mass="0.0906"/>
                <site name="link_ankle_l" size="0.008"/>
                <body name="leg_l_5">
                  <joint name="ankle_roll_l" type="hinge" axis="-0.771840 0 0.635816" range="-0.471239 0.471239"/>
                  <geom name="sole_l" class="sole" pos="0.012 0 -0.034" size="0.12 0.045 0.008" mass="0.6216"/>
                  <site name="foot_l" pos="0.012 0 -0.042" size="0.01"/>
                  <site name="foot_l_c1" class="corner" pos="0.117 0.045 -0.042"/>
                  <site name="foot_l_c2" class="corner" pos="0.117 -0.045 -0.042"/>
                  <site name="foot_l_c3" class="corner" pos="-0.093 0.045 -0.042"/>
                  <site name="foot_l_c4" class="corner" pos="-0.093 -0.045 -0.042"/>
                </body>
              </body>
            </body>
            <body name="leg_l_femur" pos="0 0.0669 -0.09" euler="0 -1.221730 0">
              <joint name="femur_l" class="passive" type="hinge" axis="0 1 0" range="0.174533 1.221730"/>
              <geom class="body" type="capsule" fromto="0 0 0 0.129945 0 -0.357092" size="0.03" mass="3.946"/>
              <body name="leg_l_knee" pos="0.129945 0 -0.357092" euler="0 2.443461 0">
                <joint name="knee_l" class="passive" type="hinge" axis="0 -1 0" range="0.349066 2.443461"/>
                <geom class="body" type="capsule" fromto="0 0 0 -0.130 0 -0.357" size="0.022" mass="1.024"/>
                <site name="link_shank_l" pos="-0.130 0 -0.357" size="0.008"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ================= right leg (mirror of the left in y) ================= -->
      <body name="leg_r_1" pos="-0.01602 -0.08 -0.0585">
        <joint name="hip_yaw_r" type="hinge" axis="0 0 1" range="-0.698132 0.261799"/>
        <geom class="body" type="capsule" fromto="0 0 0 0 0 -0.08" size="0.04" mass="2.895"/>
        <body name="leg_r_2" pos="0.015024 0 -0.0925">
          <joint name="hip_pitch_r" type="hinge" axis="0 1 0" range="-0.741765 0.741765"/>
          <geom type="sphere" size="0.03" mass="0.0905"/>
          <body name="leg_r_3">
            <joint name="hip_roll_r" type="hinge" axis="1 0 0" range="-0.471239 0.471239"/>
            <geom class="body" type="capsule" fromto="0 0 0 0 -0.0669 -0.09" size="0.045" mass="3.452"/>
            <body name="leg_r_length" pos="0 -0.0669 -0.09" quat="0 0 1 0">
              <joint name="leg_length_r" type="slide" axis="0 0 1" range="0.132 0.714"/>
              <geom class="body" type="capsule" fromto="0 0 0 0 0 -0.12" size="0.015" mass="0.1"/>
              <body name="leg_r_4" quat="0 0 1 0">
                <joint name="ankle_pitch_r" type="hinge" axis="0 1 0" range="-0.741765 0.741765" ref="0.34"/>
                <geom type="sphere" size="0.022" mass="0.0906"/>
                <site name="link_ankle_r" size="0.008"/>
                <body name="leg_r_5">
                  <joint name="ankle_roll_r" type="hinge" axis="-0.771840 0 0.635816" range="-0.471239 0.471239"/>
                  <geom name="sole_r" class="sole" pos="0.012 0 -0.034" size="0.12 0.045 0.008" mass="0.6216"/>
                  <site name="foot_r" pos="0.012 0 -0.042" size="0.01"/>
                  <site name="foot_r_c1" class="corner" pos="0.117 0.045 -0.042"/>
                  <site name="foot_r_c2" class="corner" pos="0.117 -0.045 -0.042"/>
                  <site name="foot_r_c3" class="corner" pos="-0.093 0.045 -0.042"/>
                  <site name="foot_r_c4" class="corner" pos="-0.093 -0.045 -0.042"/>
                </body>
              </body>
            </body>
            <body name="leg_r_femur" pos="0 -0.0669 -0.09" euler="0 -1.221730 0">
              <joint name="femur_r" class="passive" type="hinge" axis="0 1 0" range="0.174533 1.221730"/>
              <geom class="body" type="capsule" fromto="0 0 0 0.129945 0 -0.357092" size="0.03" mass="3.946"/>
              <body name="leg_r_knee" pos="0.129945 0 -0.357092" euler="0 2.443461 0">
                <joint name="knee_r" class="passive" type="hinge" axis="0 -1 0" range="0.349066 2.443461"/>
                <geom class="body" type="capsule" fromto="0 0 0 -0.130 0 -0.357" size="0.022" mass="1.024"/>
                <site name="link_shank_r" pos="-0.130 0 -0.357" size="0.008"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <connect name="linkage_l" site1="link_shank_l" site2="link_ankle_l" solref="0.002 1" solimp="0.99 0.999 0.001"/>
    <connect name="linkage_r" site1="link_shank_r" site2="link_ankle_r" solref="0.002 1" solimp="0.99 0.999 0.001"/>
  </equality>

  <!-- the robot's own actuator limits (kangaroo.md); runsim.robot.load_model(torque_limits="thesis")
       widens every range to the thesis's 1000 (N m or N) -->
  <actuator>
    <motor name="hip_yaw_l" joint="hip_yaw_l" ctrlrange="-80 80"/>
    <motor name="hip_pitch_l" joint="hip_pitch_l" ctrlrange="-230 230"/>
    <motor name="hip_roll_l" joint="hip_roll_l" ctrlrange="-139 139"/>
    <motor name="leg_length_l" joint="leg_length_l" ctrlrange="-1100 1100"/>
    <motor name="ankle_pitch_l" joint="ankle_pitch_l" ctrlrange="-140 140"/>
    <motor name="ankle_roll_l" joint="ankle_roll_l" ctrlrange="-82 82"/>
    <motor name="hip_yaw_r" joint="hip_yaw_r" ctrlrange="-80 80"/>
    <motor name="hip_pitch_r" joint="hip_pitch_r" ctrlrange="-230 230"/>
    <motor name="hip_roll_r" joint="hip_roll_r" ctrlrange="-139 139"/>
    <motor name="leg_length_r" joint="leg_length_r" ctrlrange="-1100 1100"/>
    <motor name="ankle_pitch_r" joint="ankle_pitch_r" ctrlrange="-140 140"/>
    <motor name="ankle_roll_r" joint="ankle_roll_r" ctrlrange="-82 82"/>
  </actuator>
</mujoco>
