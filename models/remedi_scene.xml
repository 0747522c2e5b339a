<!--
  ReMeDi twin plant: the 7-DoF arm of models/remedi_arm.urdf on its mobile robot, an F/T
  sensor, an ultrasound probe, an examination bed and a supine patient.
  World frame = arm base frame S0 (DH frame 0, z up along joint 1). The floor is 0.85 m
  below the base. Kinematics and mass properties repeat the URDF digit for digit (tests
  check it); drive parameters (armature, damping, friction) stand for DC motors with
  harmonic gears and are explained in docs/model-parameters.md.
-->
<mujoco model="remedi_scene">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <size nconmax="200" njmax="600"/>

  <visual>
    <global offwidth="1280" offheight="720" fovy="45"/>
    <quality shadowsize="2048" offsamples="4"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
    <map znear="0.01" zfar="20"/>
  </visual>

  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.62 0.64 0.66" rgb2="0.55 0.57 0.6"
             width="512" height="512"/>
    <material name="floor" texture="floor_tex" texrepeat="8 8" reflectance="0"/>
    <material name="arm_white" rgba="0.88 0.89 0.9 1" specular="0.4" shininess="0.4"/>
    <material name="arm_joint" rgba="0.18 0.36 0.62 1" specular="0.5" shininess="0.5"/>
    <material name="steel" rgba="0.45 0.46 0.48 1" specular="0.6" shininess="0.6"/>
    <material name="sensor" rgba="0.15 0.15 0.16 1" specular="0.3"/>
    <material name="probe_body" rgba="0.93 0.93 0.9 1" specular="0.3"/>
    <material name="probe_face" rgba="0.2 0.55 0.75 1"/>
    <material name="skin" rgba="0.87 0.70 0.58 1" specular="0.15" shininess="0.2"/>
    <material name="gown" rgba="0.55 0.72 0.78 1"/>
    <material name="mattress" rgba="0.25 0.45 0.5 1"/>
    <material name="bed_frame" rgba="0.7 0.72 0.74 1" specular="0.5"/>
    <material name="robot_shell" rgba="0.95 0.95 0.95 1" specular="0.3"/>
    <material name="robot_dark" rgba="0.25 0.27 0.3 1"/>
  </asset>

  <default>
    <!-- contype/conaffinity: arm (2) and probe (4) collide with the environment (1), not
         with themselves. -->
    <default class="arm">
      <geom contype="2" conaffinity="0" material="arm_white" condim="3" friction="0.6 0.005 0.0001"/>
      <joint limited="true"/>
      <motor ctrllimited="true"/>
      <!-- Links 1 and 2 cannot reach anything that collides, at any joint angles, so they are
           kept out of the collision stage. Link 1 lies within 0.078 m of joint 1's axis (the
           z axis) and above z = 0; every point of link 2 lies within 0.265 m of joint 2's
           centre (0, 0, 0.35), so above z = 0.085 and within 0.265 m of the z axis. The bed
           is below z = -0.17, the floor at z = -0.85, and every patient geom at least 0.325 m
           from the z axis (x >= 0.325: the left upper arm; breathing only raises the skin).
           tests/sim/test_contact_gate.cpp checks it over the joints' whole circle. -->
      <default class="arm_unreachable">
        <geom contype="0" conaffinity="0"/>
      </default>
    </default>
    <default class="env">
      <geom contype="1" conaffinity="6" condim="3"/>
    </default>
    <!-- The patient: rigid for the arm's links (2), not for the probe (4), whose contact
         with the skin is the tissue law in sim/tissue.cpp. -->
    <default class="patient">
      <geom contype="1" conaffinity="2" condim="3" material="skin"/>
    </default>
    <!-- The probe: collides with bed and floor, never rigidly with the patient. -->
    <default class="probe">
      <geom contype="4" conaffinity="0" condim="3" material="probe_body"/>
    </default>
    <default class="decor">
      <geom contype="0" conaffinity="0"/>
    </default>
  </default>

  <worldbody>
    <light name="ceiling" pos="0.5 0.2 2.4" dir="0 0 -1" diffuse="0.55 0.55 0.55" specular="0.2 0.2 0.2"
           castshadow="true"/>
    <light name="fill" pos="-1.5 -1.5 1.5" dir="1 1 -0.6" diffuse="0.25 0.25 0.25" castshadow="false"/>

    <geom name="floor" class="env" type="plane" pos="0 0 -0.85" size="4 4 0.05" material="floor"/>

    <!-- Mobile robot carrying the arm on its left side (decor: never in contact). -->
    <geom name="robot_platform" class="decor" type="box" pos="-0.3 0.1 -0.74" size="0.32 0.36 0.11"
          material="robot_dark"/>
    <geom name="robot_column" class="decor" type="cylinder" fromto="0 0 -0.63 0 0 -0.09" size="0.07"
          material="robot_shell"/>
    <geom name="robot_torso" class="decor" type="box" pos="-0.34 0.1 -0.1" size="0.2 0.26 0.55"
          material="robot_shell"/>
    <geom name="robot_head" class="decor" type="box" pos="-0.34 0.1 0.6" size="0.12 0.18 0.1"
          material="robot_dark"/>
    <geom name="arm_mount" class="decor" type="cylinder" fromto="0 0 -0.09 0 0 -0.005" size="0.085"
          material="steel"/>

    <!-- Examination bed: mattress top at z = -0.17 (0.68 m above the floor). -->
    <geom name="mattress" class="env" type="box" pos="0.65 0.25 -0.22" size="0.42 1.05 0.05"
          material="mattress"/>
    <geom name="bed_frame" class="env" type="box" pos="0.65 0.25 -0.3" size="0.44 1.07 0.03"
          material="bed_frame"/>
    <geom class="decor" type="cylinder" fromto="0.27 -0.74 -0.33 0.27 -0.74 -0.85" size="0.025" material="bed_frame"/>
    <geom class="decor" type="cylinder" fromto="1.03 -0.74 -0.33 1.03 -0.74 -0.85" size="0.025" material="bed_frame"/>
    <geom class="decor" type="cylinder" fromto="0.27 1.24 -0.33 0.27 1.24 -0.85" size="0.025" material="bed_frame"/>
    <geom class="decor" type="cylinder" fromto="1.03 1.24 -0.33 1.03 1.24 -0.85" size="0.025" material="bed_frame"/>

    <!-- Supine patient along y, head towards -y, left side towards the robot (-x).
         Rigid geometry for now; the probe-skin contact law lives in sim/. -->
    <body name="patient" pos="0.62 0 -0.17">
      <geom name="abdomen" class="patient" type="ellipsoid" pos="0 0.2 0" size="0.17 0.2 0.2" material="skin"/>
      <geom name="chest" class="patient" type="ellipsoid" pos="0 -0.15 0" size="0.19 0.2 0.22" material="skin"/>
      <geom name="pelvis" class="patient" type="ellipsoid" pos="0 0.45 0" size="0.18 0.15 0.16" material="gown"/>
      <geom name="neck" class="patient" type="capsule" fromto="0 -0.33 0.06 0 -0.42 0.07" size="0.055" material="skin"/>
      <geom name="head" class="patient" type="sphere" pos="0 -0.53 0.09" size="0.1" material="skin"/>
      <geom name="arm_left_upper" class="patient" type="capsule" fromto="-0.22 -0.27 0.04 -0.25 0.0 0.02" size="0.045" material="skin"/>
      <geom name="arm_left_lower" class="patient" type="capsule" fromto="-0.25 0.0 0.02 -0.24 0.26 0.03" size="0.038" material="skin"/>
      <geom name="arm_right_upper" class="patient" type="capsule" fromto="0.22 -0.27 0.04 0.25 0.0 0.02" size="0.045" material="skin"/>
      <geom name="arm_right_lower" class="patient" type="capsule" fromto="0.25 0.0 0.02 0.24 0.26 0.03" size="0.038" material="skin"/>
      <geom name="leg_left" class="patient" type="capsule" fromto="-0.09 0.55 0.04 -0.1 1.22 0.04" size="0.07" material="gown"/>
      <geom name="leg_right" class="patient" type="capsule" fromto="0.09 0.55 0.04 0.1 1.22 0.04" size="0.07" material="gown"/>
    </body>

    <camera name="overview" pos="1.7 1.5 0.9" xyaxes="-0.7446 0.6675 0 -0.3049 -0.3401 0.8896" fovy="45"/>
    <camera name="probe_closeup" pos="1.05 0.5 0.14" mode="targetbody" target="probe" fovy="40"/>
    <camera name="side" pos="0.45 -1.9 0.45" xyaxes="1 0 0 0 0.2425 0.9701" fovy="45"/>

    <!-- The arm. Body i's pos/euler are joint i's URDF origin; euler is intrinsic xyz. -->
    <body name="link1" childclass="arm">
      <joint name="joint1" axis="0 0 1" range="-2.9670597283903604 2.9670597283903604"
             armature="0.35" damping="3.0" frictionloss="4.0"/>
      <inertial pos="0 0 0.175" mass="4.0" diaginertia="0.04443333333333333 0.04443333333333333 0.0072"/>
      <geom class="arm_unreachable" type="cylinder" fromto="0 0 0 0 0 0.29" size="0.06"/>
      <geom class="arm_unreachable" type="cylinder" fromto="0 0 0 0 0 0.04" size="0.078" material="arm_joint"/>
      <body name="link2" pos="0 0 0.35" euler="1.5707963267948966 0 0">
        <joint name="joint2" axis="0 0 1" range="-2.0943951023931953 2.0943951023931953"
               armature="0.35" damping="3.0" frictionloss="4.0"/>
        <inertial pos="0 0 -0.13" mass="3.0" diaginertia="0.01916875 0.01916875 0.0045375"/>
        <geom class="arm_unreachable" type="cylinder" fromto="0 0 0.06 0 0 -0.06" size="0.07" material="arm_joint"/>
        <geom class="arm_unreachable" type="capsule" fromto="0 0 -0.05 0 0 -0.21" size="0.055"/>
        <body name="link3" pos="0 0 -0.26" euler="-1.5707963267948966 0 0">
          <joint name="joint3" axis="0 0 1" range="-2.9670597283903604 2.9670597283903604"
                 armature="0.2" damping="2.0" frictionloss="2.5"/>
          <inertial pos="0.2 0 0" mass="3.5" diaginertia="0.004375 0.04885416666666667 0.04885416666666667"/>
          <geom type="sphere" size="0.068" material="arm_joint"/>
          <geom type="capsule" fromto="0.06 0 0 0.34 0 0" size="0.05"/>
          <body name="link4" pos="0.4 0 0" euler="1.5707963267948966 0 1.5707963267948966">
            <joint name="joint4" axis="0 0 1" range="-2.6179938779914944 0.17453292519943295"
                   armature="0.2" damping="2.0" frictionloss="2.5"/>
            <inertial pos="0 0 0" mass="1.5" diaginertia="0.00216 0.00216 0.00216"/>
            <geom type="cylinder" fromto="0 0 -0.06 0 0 0.06" size="0.06" material="arm_joint"/>
            <body name="link5" pos="0 0 0" euler="1.5707963267948966 0 0">
              <joint name="joint5" axis="0 0 1" range="-2.9670597283903604 2.9670597283903604"
                     armature="0.05" damping="0.5" frictionloss="1.0"/>
              <inertial pos="0 0 0.16" mass="2.5" diaginertia="0.022598958333333334 0.022598958333333334 0.00253125"/>
              <geom type="capsule" fromto="0 0 0.07 0 0 0.27" size="0.045"/>
              <body name="link6" pos="0 0 0.32" euler="-1.5707963267948966 0 0">
                <joint name="joint6" axis="0 0 1" range="-2.0943951023931953 2.0943951023931953"
                       armature="0.05" damping="0.5" frictionloss="1.0"/>
                <inertial pos="-0.0575 0 0" mass="1.2" diaginertia="0.00096 0.0018025 0.0018025"/>
                <geom type="cylinder" fromto="0 0 -0.05 0 0 0.05" size="0.05" material="arm_joint"/>
                <geom type="capsule" fromto="-0.03 0 0 -0.115 0 0" size="0.04"/>
                <body name="link7" pos="-0.115 0 0" euler="1.5707963267948966 0 0">
                  <joint name="joint7" axis="0 0 1" range="-2.9670597283903604 2.9670597283903604"
                         armature="0.03" damping="0.3" frictionloss="0.5"/>
                  <inertial pos="0 0 0.015" mass="0.4" diaginertia="0.00019 0.00019 0.00032"/>
                  <geom type="cylinder" fromto="0 0 -0.01 0 0 0.03" size="0.042" material="arm_joint"/>
                  <site name="flange" pos="0 0 0.03" size="0.005" group="4"/>
                  <!-- F/T sensor: welded between the flange and the probe mount. -->
                  <body name="ft_sensor" pos="0 0 0.03">
                    <inertial pos="0 0 0.0175" mass="0.25" diaginertia="0.00012552083333333333 0.00012552083333333333 0.0002"/>
                    <geom type="cylinder" fromto="0 0 0 0 0 0.035" size="0.04" material="sensor"/>
                    <!-- The tool: probe and mount. Its origin is the sensor's measuring face. -->
                    <body name="probe" pos="0 0 0.035">
                      <inertial pos="0 0 0.07" mass="0.35" diaginertia="0.0007729166666666667 0.0008195833333333333 9.916666666666667e-05"/>
                      <site name="ft" pos="0 0 0" size="0.005" group="4"/>
                      <geom name="probe_mount" class="probe" type="cylinder" fromto="0 0 0 0 0 0.02" size="0.032" material="steel"/>
                      <geom name="probe_handle" class="probe" type="capsule" fromto="0 0 0.035 0 0 0.11" size="0.019" material="probe_body"/>
                      <geom name="probe_neck" class="probe" type="box" pos="0 0 0.125" size="0.012 0.022 0.018" material="probe_body"/>
                      <geom name="probe_head" class="probe" type="cylinder" fromto="0 -0.03 0.147 0 0.03 0.147" size="0.013" material="probe_face"/>
                      <!-- The ultrasound scan plane is the x_P-y_P plane of this site: beams along
                           x_P (out of the face), the array along y_P (the head's axis). docs/ultrasound.md -->
                      <site name="tip" pos="0 0 0.16" euler="0 -1.5707963267948966 0" size="0.004" group="4"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="motor1" joint="joint1" class="arm" ctrlrange="-80 80"/>
    <motor name="motor2" joint="joint2" class="arm" ctrlrange="-120 120"/>
    <motor name="motor3" joint="joint3" class="arm" ctrlrange="-60 60"/>
    <motor name="motor4" joint="joint4" class="arm" ctrlrange="-60 60"/>
    <motor name="motor5" joint="joint5" class="arm" ctrlrange="-20 20"/>
    <motor name="motor6" joint="joint6" class="arm" ctrlrange="-20 20"/>
    <motor name="motor7" joint="joint7" class="arm" ctrlrange="-10 10"/>
  </actuator>

  <sensor>
    <force name="ft_force" site="ft"/>
    <torque name="ft_torque" site="ft"/>
  </sensor>
</mujoco>
