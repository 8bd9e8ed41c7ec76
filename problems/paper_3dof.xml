<mujoco model="Sheu &amp; Lee III-B: 3 joints, 7 tendons (pattern (17))">
  <!-- written by synth export (tendon model: pulley). Planar chain in the x-z plane, hinges
       about -y. Scale S = 0.008333333333333333 m per unit of B: pulley (i, j) is a wrapping cylinder of
       radius S|b_ij| on joint i's axis, wrapped by tendon j on the +z side if b_ij > 0, -z
       if b_ij < 0 (side sites); a tendon with b_ij = 0 passes through a site on joint i's
       axis (zero moment arm). MuJoCo's moment arm -dL_j/dq_i = S b_ij; motor gear = -1/S,
       so control = tension xi_j >= 0 in B's units, actuator_moment = B, qfrc_actuator = B xi.
       Controls and forces limited to [tension_min, tension_max]. Nothing collides. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="implicitfast"/>
  <custom>
    <numeric name="synth_scale" data="0.008333333333333333"/>
  </custom>
  <default>
    <joint type="hinge" axis="0 -1 0" damping="0" range="-1.5707963267948966 1.5707963267948966"/>
    <geom type="capsule" size="0.008" contype="0" conaffinity="0" rgba="0.35 0.45 0.7 1"/>
    <site size="0.0012" rgba="0.9 0.9 0.9 1"/>
  </default>
  <worldbody>
    <light pos="0 -1 1" dir="0 1 -1"/>
    <geom name="base" type="cylinder" size="0.0128 0.008" euler="1.5708 0 0" rgba="0.2 0.2 0.2 1"/>
    <site name="t1_anchor" pos="-0.06 -0.06 0"/>
    <site name="t1_in1" pos="-0.003849001794597505 -0.06 0"/>
    <site name="t1_side1" pos="0.003535533905932738 -0.06 -0.0035355339059327372"/>
    <site name="t2_anchor" pos="-0.06 -0.04 0"/>
    <site name="t2_in1" pos="-0.009622504486493762 -0.04 0"/>
    <site name="t2_side1" pos="0.008838834764831846 -0.04 0.008838834764831844"/>
    <site name="t3_anchor" pos="-0.06 -0.02 0"/>
    <site name="t4_anchor" pos="-0.06 0 0"/>
    <site name="t4_in1" pos="-0.006735753140545633 0 0"/>
    <site name="t4_side1" pos="0.006187184335382291 0 -0.00618718433538229"/>
    <site name="t5_anchor" pos="-0.06 0.02 0"/>
    <site name="t5_in1" pos="-0.006735753140545633 0.02 0"/>
    <site name="t5_side1" pos="0.006187184335382291 0.02 0.00618718433538229"/>
    <site name="t6_anchor" pos="-0.06 0.04 0"/>
    <site name="t7_anchor" pos="-0.06 0.06 0"/>
    <site name="t7_in1" pos="-0.00769800358919501 0.06 0"/>
    <site name="t7_side1" pos="0.007071067811865476 0.06 0.0070710678118654745"/>
    <body name="link1" pos="0 0 0">
      <joint name="joint1"/>
      <geom name="link1" fromto="0 0 0 0.1 0 0" mass="0.05"/>
      <geom name="pulley1_1" type="cylinder" size="0.0033333333333333335 0.006666666666666667" pos="0 -0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
      <site name="t1_out1" pos="0.003849001794597505 -0.06 0"/>
      <site name="t1_in2" pos="0.08075499102701247 -0.06 0"/>
      <site name="t1_side2" pos="0.1176776695296637 -0.06 -0.017677669529663688"/>
      <geom name="pulley1_2" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 -0.04 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
      <site name="t2_out1" pos="0.009622504486493762 -0.04 0"/>
      <site name="t2_in2" pos="0.09037749551350624 -0.04 0"/>
      <site name="t2_side2" pos="0.10883883476483185 -0.04 0.008838834764831844"/>
      <site name="t3_axis1" pos="0 -0.02 0"/>
      <site name="t3_in2" pos="0.0884529946162075 -0.02 0"/>
      <site name="t3_side2" pos="0.11060660171779822 -0.02 0.010606601717798212"/>
      <geom name="pulley1_4" type="cylinder" size="0.005833333333333333 0.006666666666666667" pos="0 0 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
      <site name="t4_out1" pos="0.006735753140545633 0 0"/>
      <site name="t4_in2" pos="0.09037749551350624 0 0"/>
      <site name="t4_side2" pos="0.10883883476483185 0 -0.008838834764831844"/>
      <geom name="pulley1_5" type="cylinder" size="0.005833333333333333 0.006666666666666667" pos="0 0.02 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
      <site name="t5_out1" pos="0.006735753140545633 0.02 0"/>
      <site name="t5_in2" pos="0.08075499102701247 0.02 0"/>
      <site name="t5_side2" pos="0.1176776695296637 0.02 0.017677669529663688"/>
      <site name="t6_axis1" pos="0 0.04 0"/>
      <site name="t6_in2" pos="0.09037749551350624 0.04 0"/>
      <site name="t6_side2" pos="0.10883883476483185 0.04 0.008838834764831844"/>
      <geom name="pulley1_7" type="cylinder" size="0.006666666666666667 0.006666666666666667" pos="0 0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
      <site name="t7_out1" pos="0.00769800358919501 0.06 0"/>
      <site name="t7_in2" pos="0.09037749551350624 0.06 0"/>
      <site name="t7_side2" pos="0.10883883476483185 0.06 0.008838834764831844"/>
      <body name="link2" pos="0.1 0 0">
        <joint name="joint2"/>
        <geom name="link2" fromto="0 0 0 0.1 0 0" mass="0.05"/>
        <geom name="pulley2_1" type="cylinder" size="0.016666666666666666 0.006666666666666667" pos="0 -0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t1_out2" pos="0.019245008972987525 -0.06 0"/>
        <site name="t1_in3" pos="0.09037749551350624 -0.06 0"/>
        <site name="t1_side3" pos="0.10883883476483185 -0.06 -0.008838834764831844"/>
        <geom name="pulley2_2" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 -0.04 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t2_out2" pos="0.009622504486493762 -0.04 0"/>
        <site name="t2_in3" pos="0.09037749551350624 -0.04 0"/>
        <site name="t2_side3" pos="0.10883883476483185 -0.04 0.008838834764831844"/>
        <geom name="pulley2_3" type="cylinder" size="0.01 0.006666666666666667" pos="0 -0.02 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t3_out2" pos="0.011547005383792514 -0.02 0"/>
        <site name="t3_in3" pos="0.0884529946162075 -0.02 0"/>
        <site name="t3_side3" pos="0.11060660171779822 -0.02 0.010606601717798212"/>
        <geom name="pulley2_4" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 0 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t4_out2" pos="0.009622504486493762 0 0"/>
        <geom name="pulley2_5" type="cylinder" size="0.016666666666666666 0.006666666666666667" pos="0 0.02 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t5_out2" pos="0.019245008972987525 0.02 0"/>
        <geom name="pulley2_6" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 0.04 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t6_out2" pos="0.009622504486493762 0.04 0"/>
        <site name="t6_in3" pos="0.07113248654051872 0.04 0"/>
        <site name="t6_side3" pos="0.12651650429449554 0.04 -0.026516504294495535"/>
        <geom name="pulley2_7" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
        <site name="t7_out2" pos="0.009622504486493762 0.06 0"/>
        <site name="t7_in3" pos="0.09518874775675312 0.06 0"/>
        <site name="t7_side3" pos="0.10441941738241593 0.06 -0.004419417382415922"/>
        <body name="link3" pos="0.1 0 0">
          <joint name="joint3"/>
          <geom name="link3" fromto="0 0 0 0.1 0 0" mass="0.05"/>
          <geom name="pulley3_1" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 -0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
          <site name="t1_out3" pos="0.009622504486493762 -0.06 0"/>
          <geom name="pulley3_2" type="cylinder" size="0.008333333333333333 0.006666666666666667" pos="0 -0.04 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
          <site name="t2_out3" pos="0.009622504486493762 -0.04 0"/>
          <geom name="pulley3_3" type="cylinder" size="0.01 0.006666666666666667" pos="0 -0.02 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
          <site name="t3_out3" pos="0.011547005383792514 -0.02 0"/>
          <geom name="pulley3_6" type="cylinder" size="0.025 0.006666666666666667" pos="0 0.04 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
          <site name="t6_out3" pos="0.028867513459481287 0.04 0"/>
          <geom name="pulley3_7" type="cylinder" size="0.004166666666666667 0.006666666666666667" pos="0 0.06 0" zaxis="0 1 0" density="0" group="1" rgba="0.3 0.8 0.3 0.5"/>
          <site name="t7_out3" pos="0.004811252243246881 0.06 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="tendon1" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 1 of B -->
      <site site="t1_anchor"/>
      <site site="t1_in1"/>
      <geom geom="pulley1_1" sidesite="t1_side1"/>
      <site site="t1_out1"/>
      <site site="t1_in2"/>
      <geom geom="pulley2_1" sidesite="t1_side2"/>
      <site site="t1_out2"/>
      <site site="t1_in3"/>
      <geom geom="pulley3_1" sidesite="t1_side3"/>
      <site site="t1_out3"/>
    </spatial>
    <spatial name="tendon2" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 2 of B -->
      <site site="t2_anchor"/>
      <site site="t2_in1"/>
      <geom geom="pulley1_2" sidesite="t2_side1"/>
      <site site="t2_out1"/>
      <site site="t2_in2"/>
      <geom geom="pulley2_2" sidesite="t2_side2"/>
      <site site="t2_out2"/>
      <site site="t2_in3"/>
      <geom geom="pulley3_2" sidesite="t2_side3"/>
      <site site="t2_out3"/>
    </spatial>
    <spatial name="tendon3" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 3 of B -->
      <site site="t3_anchor"/>
      <site site="t3_axis1"/>
      <site site="t3_in2"/>
      <geom geom="pulley2_3" sidesite="t3_side2"/>
      <site site="t3_out2"/>
      <site site="t3_in3"/>
      <geom geom="pulley3_3" sidesite="t3_side3"/>
      <site site="t3_out3"/>
    </spatial>
    <spatial name="tendon4" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 4 of B -->
      <site site="t4_anchor"/>
      <site site="t4_in1"/>
      <geom geom="pulley1_4" sidesite="t4_side1"/>
      <site site="t4_out1"/>
      <site site="t4_in2"/>
      <geom geom="pulley2_4" sidesite="t4_side2"/>
      <site site="t4_out2"/>
    </spatial>
    <spatial name="tendon5" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 5 of B -->
      <site site="t5_anchor"/>
      <site site="t5_in1"/>
      <geom geom="pulley1_5" sidesite="t5_side1"/>
      <site site="t5_out1"/>
      <site site="t5_in2"/>
      <geom geom="pulley2_5" sidesite="t5_side2"/>
      <site site="t5_out2"/>
    </spatial>
    <spatial name="tendon6" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 6 of B -->
      <site site="t6_anchor"/>
      <site site="t6_axis1"/>
      <site site="t6_in2"/>
      <geom geom="pulley2_6" sidesite="t6_side2"/>
      <site site="t6_out2"/>
      <site site="t6_in3"/>
      <geom geom="pulley3_6" sidesite="t6_side3"/>
      <site site="t6_out3"/>
    </spatial>
    <spatial name="tendon7" width="0.00096" rgba="0.9 0.3 0.3 1">  <!-- column 7 of B -->
      <site site="t7_anchor"/>
      <site site="t7_in1"/>
      <geom geom="pulley1_7" sidesite="t7_side1"/>
      <site site="t7_out1"/>
      <site site="t7_in2"/>
      <geom geom="pulley2_7" sidesite="t7_side2"/>
      <site site="t7_out2"/>
      <site site="t7_in3"/>
      <geom geom="pulley3_7" sidesite="t7_side3"/>
      <site site="t7_out3"/>
    </spatial>
  </tendon>
  <actuator>
    <motor name="tendon1" tendon="tendon1" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon2" tendon="tendon2" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon3" tendon="tendon3" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon4" tendon="tendon4" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon5" tendon="tendon5" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon6" tendon="tendon6" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
    <motor name="tendon7" tendon="tendon7" gear="-120" ctrlrange="0 1" forcerange="0 1"/>
  </actuator>
</mujoco>
