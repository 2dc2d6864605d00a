<!--
  The Bento Arm (BLINC lab, University of Alberta) doing the sorting task of Travnik & Pilarski
  (ICORR 2017). No CAD-derived model is public: this one is built from the numbers collected in
  the project's bento-arm-facts notes. Sources, per constant:
    [KIN]  BLINCdev/brachIOplexus BentoArm_Utilities/inverse_kinematics.py (link offsets, cm,
           "measured using the SolidWorks model").
    [RNG]  BLINCdev/brachIOplexus BentoArm_Utilities/robot.py (joint ranges in Dynamixel ticks,
           0.088 deg/tick, 2048 = centre; hand closed -0.15 rad, open 1.14 rad).
    [EM]   ROBOTIS e-manual: servo masses (MX-28 77 g, MX-64 135 g, MX-106 153 g), stall torque.
    [BAM]  Rhoban/bam identification converted to MuJoCo position actuators (kp, forcerange,
           damping, armature, frictionloss) for MX-64 and MX-106; MX-28 values are datasheet
           estimates.
    [BOM]  BLINCdev/Bento-Arm-Hardware printing guide: slewing bearing 196 g, brackets 8-31 g,
           printed shells and tubes 4-43 g.
    [EST]  an estimate (no public number): placeholder for proper system identification.
  Units: m, kg, s, rad. Joint sign conventions: shoulder about +z; elbow and wrist flexion about
  +y, so a positive angle lowers the distal link; wrist rotation about +x (along the forearm);
  gripper about the hand's +z, positive opens.
-->
<mujoco model="bento_arm">
  <compiler angle="radian" autolimits="true"/>
  <!-- 1/300 s x 10 substeps (FRAME_SKIP in arm.py) = exactly 30 Hz control, the rate the Bento
       Arm software reads its servos [EST: speed/accuracy trade-off for >= 100x real time; the
       trials succeed alike at 1/450 s and 1/600 s, and the loads agree to 0.002]. Elliptic cones let the chopstick pads hold
       the object by friction; impratio 10 (as in Fetch) made a box dropped into a bin bounce
       out at 100+ rad/s here, so it stays at 1. Newton converges in a few iterations here;
       the caps only bound the worst step. -->
  <option timestep="0.0033333333333333335" integrator="implicitfast" cone="elliptic"
          impratio="1" iterations="10" ls_iterations="5">
    <flag warmstart="enable"/>
  </option>
  <size memory="2M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <quality shadowsize="2048"/>
  </visual>

  <default>
    <!-- Arm links: visual and inertial only; they collide with nothing [EST: simplification]. -->
    <geom contype="0" conaffinity="0" rgba="0.85 0.85 0.88 1"/>
    <!-- Servo cases: boxes of the datasheet dimensions [EM] (MX-28 35.6 x 50.6 x 35.5 mm,
         MX-64 40.2 x 61.1 x 41 mm, MX-106 40.2 x 65.1 x 46 mm); mounting [EST]. -->
    <default class="servo">
      <geom type="box" rgba="0.12 0.12 0.14 1"/>
    </default>
    <!-- Things the object touches: collide with the object only (contype 1 / conaffinity 2 against
         the object's 2 / 1), never with each other. -->
    <default class="prop">
      <!-- Wood / printed plastic on plastic: friction 0.8 [EST]. -->
      <geom contype="1" conaffinity="2" condim="3" friction="0.8 0.005 0.0001"
            rgba="0.55 0.45 0.35 1"/>
    </default>
    <!-- Chopstick pads, 5 x 0.3 x 1.6 cm, rubber-like friction 1.2 [EST]; condim 4 adds
         torsional friction so the pinched object does not pivot about the pinch axis. -->
    <default class="pad">
      <geom type="box" contype="1" conaffinity="2" condim="4" friction="1.2 0.02 0.0001"
            rgba="0.2 0.2 0.2 1"/>
    </default>
    <!-- Joints: armature, damping and frictionloss per servo [BAM]; MX-28 [EST]. -->
    <default class="mx106">
      <joint armature="0.027" damping="1.66" frictionloss="0.10"/>
      <position kp="43" forcerange="-8.9 8.9"/>
    </default>
    <default class="mx64">
      <joint armature="0.012" damping="0.68" frictionloss="0.09"/>
      <position kp="24" forcerange="-4.9 4.9"/>
    </default>
    <default class="mx28">
      <joint armature="0.006" damping="0.43" frictionloss="0.05"/>
      <position kp="12" forcerange="-2.5 2.5"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256"
             rgb1="0.62 0.64 0.66" rgb2="0.55 0.57 0.60"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light pos="0.3 -0.6 1.2" dir="-0.2 0.5 -1" diffuse="0.8 0.8 0.8"/>
    <!-- Table top: the arm's base stands on it at the origin. -->
    <geom name="table" class="prop" type="plane" size="1 1 0.01" material="grid"/>

    <!-- Base: post 32 cm [KIN], extender 12 cm [KIN]; the shoulder MX-64's case is fixed to it. -->
    <geom name="post" type="cylinder" fromto="0 0 0 0 0 0.32" size="0.02"/>
    <geom name="extender" type="box" pos="0.06 0 0.31" size="0.07 0.02 0.01"/>
    <geom name="shoulder_servo" class="servo" pos="0.12 0 0.275" size="0.0201 0.03055 0.0205"/>

    <!-- Shoulder origin 6.99 cm below the extender [KIN]. -->
    <body name="shoulder_link" pos="0.12 0 0.2501">
      <joint name="shoulder" class="mx64" axis="0 0 1" range="-1.564660 1.572330"/>
      <!-- Rotating half of the 196 g slewing bearing [BOM, EST: half rotates]. -->
      <geom name="bearing" type="cylinder" pos="0 0 0.005" size="0.04 0.005" mass="0.098"/>
      <!-- Upper-arm bracket, 31 g [BOM]. -->
      <geom name="upper_arm" type="box" pos="0.015 0 0.06" size="0.02 0.025 0.055" mass="0.031"/>
      <!-- Elbow MX-106 case (153 g [EM]) rides on the upper arm. -->
      <geom name="elbow_servo" class="servo" pos="0.029 0 0.1" size="0.0201 0.03255 0.023"
            mass="0.153"/>

      <!-- Shoulder to elbow (2.9, 0, 12.503) cm [KIN]. -->
      <body name="forearm" pos="0.029 0 0.12503">
        <joint name="elbow" class="mx106" axis="0 1 0" range="-0.404971 0.800738"/>
        <!-- Printed forearm tube 43 g and two brackets 2 x 31 g [BOM, EST: heaviest parts]. -->
        <geom name="forearm_tube" type="capsule" fromto="0.02 0 0 0.13 0 0" size="0.018"
              mass="0.043"/>
        <geom name="forearm_brackets" type="box" pos="0.01 0 0" size="0.015 0.03 0.02"
              mass="0.062"/>
        <!-- Wrist-rotation MX-28 (77 g [EM]) at the forearm's far end. -->
        <geom name="wrist_rotation_servo" class="servo" pos="0.125 0 0" size="0.0178 0.01775 0.0253"
              mass="0.077"/>

        <!-- Elbow to forearm (15.123, 0, -0.225) cm [KIN]. -->
        <body name="wrist_rotation_link" pos="0.15123 0 -0.00225">
          <joint name="wrist_rotation" class="mx28" axis="1 0 0" range="-1.564660 1.572330"/>
          <!-- Bracket 20 g [BOM] and the wrist-flexion MX-28 (77 g [EM]). -->
          <geom name="wrist_bracket" type="box" pos="0.02 0 0" size="0.02 0.02 0.02" mass="0.020"/>
          <geom name="wrist_flexion_servo" class="servo" pos="0.035 0 0" size="0.0178 0.0253 0.01775"
                mass="0.077"/>

          <!-- Forearm to wrist (4.38, 0, 0.065) cm [KIN]. -->
          <body name="hand" pos="0.0438 0 0.00065">
            <joint name="wrist_flexion" class="mx28" axis="0 1 0" range="-1.929748 1.963495"/>
            <!-- Hand shell 30 g [BOM] and the gripper MX-28 (77 g [EM]). -->
            <geom name="hand_shell" type="box" pos="0.04 0 0" size="0.04 0.022 0.02"
                  mass="0.030"/>
            <geom name="gripper_servo" class="servo" pos="0.055 0.01 0" size="0.0253 0.0178 0.01775"
                  mass="0.077"/>
            <!-- Fixed chopstick: wrist to hand (8.43, 0, 0.073) cm, then 10.52 cm to the tip
                 [KIN]; 6 g [EST]. -->
            <geom name="fixed_chopstick" type="capsule" fromto="0.0843 0 0.0007 0.1895 0 0.0007"
                  size="0.004" mass="0.006"/>
            <geom name="fixed_pad" class="pad" pos="0.163 0.0055 0.0007"
                  size="0.025 0.0015 0.008" mass="0.002"/>
            <site name="fixed_pad" type="box" pos="0.163 0.0055 0.0007" size="0.026 0.003 0.009"
                  group="4"/>
            <site name="grasp" pos="0.163 0.031 0.0007" size="0.004" group="4"/>

            <!-- Moving chopstick, hinged 3 cm beside the fixed one [EST]; at 0 rad its tip meets
                 the fixed chopstick's tip. -->
            <body name="chopstick" pos="0.0843 0.03 0.0007" euler="0 0 -0.2637">
              <joint name="gripper" class="mx28" axis="0 0 1" range="-0.184078 1.153554"/>
              <geom name="moving_chopstick" type="capsule" fromto="0 0 0 0.1085 0 0" size="0.004"
                    mass="0.006"/>
              <!-- Angled on its chopstick so that at 0.62 rad (GRIP_CONTACT in arm.py) it lies
                   flat on the object's face, parallel to the fixed pad [EST: design choice]. -->
              <geom name="moving_pad" class="pad" pos="0.08161 -0.00636 0" euler="0 0 -0.3563"
                    size="0.025 0.0015 0.008" mass="0.002"/>
              <site name="moving_pad" type="box" pos="0.08161 -0.00636 0" euler="0 0 -0.3563"
                    size="0.026 0.003 0.009" group="4"/>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- Pick-up pedestal and three open bins on the table; positions follow the arm's reach
         at the operator's pick and drop poses [EST: the lab's layout is not published]. -->
    <geom name="pedestal" class="prop" type="box" pos="0.45289 -0.14653 0.12296" euler="0 0 -0.5"
          size="0.02 0.02 0.12296"/>
    <!-- Bins: floor 15 cm above the table, 12 x 12 cm inside, 6 cm walls [EST]; each centred under
         the grasp point at its drop pose (shoulder 0.1 / 0.5 / 0.9 rad, elbow 0.3 rad). -->
    <body name="bin_light" pos="0.49286 0.06857 0.15" euler="0 0 0.1819">
      <geom name="bin_light_stand" type="cylinder" pos="0 0 -0.079" size="0.015 0.075"
            rgba="0.45 0.37 0.29 1"/>
      <geom name="bin_light_floor" class="prop" type="box" pos="0 0 -0.002" size="0.064 0.064 0.002"/>
      <geom class="prop" type="box" pos="0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="-0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="0 0.06 0.03" size="0.064 0.004 0.03"/>
      <geom class="prop" type="box" pos="0 -0.06 0.03" size="0.064 0.004 0.03"/>
    </body>
    <body name="bin_medium" pos="0.43673 0.20835 0.15" euler="0 0 0.5819">
      <geom name="bin_medium_stand" type="cylinder" pos="0 0 -0.079" size="0.015 0.075"
            rgba="0.45 0.37 0.29 1"/>
      <geom name="bin_medium_floor" class="prop" type="box" pos="0 0 -0.002" size="0.064 0.064 0.002"/>
      <geom class="prop" type="box" pos="0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="-0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="0 0.06 0.03" size="0.064 0.004 0.03"/>
      <geom class="prop" type="box" pos="0 -0.06 0.03" size="0.064 0.004 0.03"/>
    </body>
    <body name="bin_heavy" pos="0.33059 0.31525 0.15" euler="0 0 0.9819">
      <geom name="bin_heavy_stand" type="cylinder" pos="0 0 -0.079" size="0.015 0.075"
            rgba="0.45 0.37 0.29 1"/>
      <geom name="bin_heavy_floor" class="prop" type="box" pos="0 0 -0.002" size="0.064 0.064 0.002"/>
      <geom class="prop" type="box" pos="0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="-0.06 0 0.03" size="0.004 0.064 0.03"/>
      <geom class="prop" type="box" pos="0 0.06 0.03" size="0.064 0.004 0.03"/>
      <geom class="prop" type="box" pos="0 -0.06 0.03" size="0.064 0.004 0.03"/>
    </body>

    <!-- The object in play: one free box reused for every trial; the env sets its mass and
         colour to the trial's object (light / medium / heavy). 4 x 4 x 7 cm [EST]. condim 3:
         only its contacts with the pads (condim 4) need torsional friction. -->
    <body name="object" pos="0.45289 -0.14653 0.28092" euler="0 0 -0.5">
      <freejoint name="object"/>
      <!-- Printed plastic on the rubber pads: friction 1.0 [EST]. -->
      <geom name="object" type="box" size="0.02 0.02 0.035" mass="0.2" contype="2"
            conaffinity="1" condim="3" friction="1.0 0.02 0.0001" rgba="0.2 0.5 0.9 1"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Dynamixel position control: goal position in, torque limited to the stall torque. -->
    <position name="shoulder" class="mx64" joint="shoulder" ctrlrange="-1.564660 1.572330"/>
    <position name="elbow" class="mx106" joint="elbow" ctrlrange="-0.404971 0.800738"/>
    <position name="wrist_rotation" class="mx28" joint="wrist_rotation"
              ctrlrange="-1.564660 1.572330"/>
    <position name="wrist_flexion" class="mx28" joint="wrist_flexion" ctrlrange="-1.929748 1.963495"/>
    <position name="gripper" class="mx28" joint="gripper" ctrlrange="-0.184078 1.153554"/>
  </actuator>

  <!-- Contact on each chopstick pad: the env's grasp detection (not a Bento Arm sensor). -->
  <sensor>
    <touch name="fixed_pad_touch" site="fixed_pad"/>
    <touch name="moving_pad_touch" site="moving_pad"/>
  </sensor>
</mujoco>
