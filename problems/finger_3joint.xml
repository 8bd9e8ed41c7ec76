<!-- 3-joint planar finger, 7 spatial tendons through sites (routing of problems/paper_3dof.toml, 4 mm per unit). Written by problems/make_hand.py. -->
<mujoco model="finger_3joint">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 0"/>
  <default><geom rgba="0.8 0.7 0.6 1" density="1000"/><site rgba="0.2 0.2 0.9 1"/><tendon width="0.0008" rgba="0.9 0.2 0.2 1"/></default>
  <worldbody>
    <geom type="box" pos="-0.02 0 0" size="0.02 0.01 0.01"/>
    <site name="t1_o" pos="-0.02 0 0.0016" size="0.001"/>
    <site name="t1_0a" pos="-0.003 0 0.0016" size="0.001"/>
    <site name="t2_o" pos="-0.02 0 -0.004" size="0.001"/>
    <site name="t2_0a" pos="-0.003 0 -0.004" size="0.001"/>
    <site name="t4_o" pos="-0.02 0 0.0028" size="0.001"/>
    <site name="t4_0a" pos="-0.003 0 0.0028" size="0.001"/>
    <site name="t5_o" pos="-0.02 0 -0.0028" size="0.001"/>
    <site name="t5_0a" pos="-0.003 0 -0.0028" size="0.001"/>
    <site name="t7_o" pos="-0.02 0 -0.0032" size="0.001"/>
    <site name="t7_0a" pos="-0.003 0 -0.0032" size="0.001"/>
    <body name="proximal" pos="0 0 0">
      <joint name="mcp" type="hinge" axis="0 1 0" range="-0.3 1"/>
      <geom type="capsule" fromto="0 0 0 0.045 0 0" size="0.007"/>
      <site name="t1_0b" pos="0.003 0 0.0016" size="0.001"/>
      <site name="t1_1a" pos="0.042 0 0.008" size="0.001"/>
      <site name="t2_0b" pos="0.003 0 -0.004" size="0.001"/>
      <site name="t2_1a" pos="0.042 0 -0.004" size="0.001"/>
      <site name="t3_o" pos="0.0135 0 -0.0048" size="0.001"/>
      <site name="t3_0a" pos="0.042 0 -0.0048" size="0.001"/>
      <site name="t4_0b" pos="0.003 0 0.0028" size="0.001"/>
      <site name="t4_1a" pos="0.042 0 0.004" size="0.001"/>
      <site name="t5_0b" pos="0.003 0 -0.0028" size="0.001"/>
      <site name="t5_1a" pos="0.042 0 -0.008" size="0.001"/>
      <site name="t6_o" pos="0.0135 0 -0.004" size="0.001"/>
      <site name="t6_0a" pos="0.042 0 -0.004" size="0.001"/>
      <site name="t7_0b" pos="0.003 0 -0.0032" size="0.001"/>
      <site name="t7_1a" pos="0.042 0 -0.004" size="0.001"/>
      <body name="middle" pos="0.045 0 0">
        <joint name="pip" type="hinge" axis="0 1 0" range="0 1.2"/>
        <geom type="capsule" fromto="0 0 0 0.03 0 0" size="0.007"/>
        <site name="t1_1b" pos="0.003 0 0.008" size="0.001"/>
        <site name="t1_2a" pos="0.027 0 0.004" size="0.001"/>
        <site name="t2_1b" pos="0.003 0 -0.004" size="0.001"/>
        <site name="t2_2a" pos="0.027 0 -0.004" size="0.001"/>
        <site name="t3_0b" pos="0.003 0 -0.0048" size="0.001"/>
        <site name="t3_1a" pos="0.027 0 -0.0048" size="0.001"/>
        <site name="t4_1b" pos="0.003 0 0.004" size="0.001"/>
        <site name="t4_i" pos="0.018 0 0.004" size="0.001"/>
        <site name="t5_1b" pos="0.003 0 -0.008" size="0.001"/>
        <site name="t5_i" pos="0.018 0 -0.008" size="0.001"/>
        <site name="t6_0b" pos="0.003 0 -0.004" size="0.001"/>
        <site name="t6_1a" pos="0.027 0 0.012" size="0.001"/>
        <site name="t7_1b" pos="0.003 0 -0.004" size="0.001"/>
        <site name="t7_2a" pos="0.027 0 0.002" size="0.001"/>
        <body name="distal" pos="0.03 0 0">
          <joint name="dip" type="hinge" axis="0 1 0" range="0 1"/>
          <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.007"/>
          <site name="t1_2b" pos="0.003 0 0.004" size="0.001"/>
          <site name="t1_i" pos="0.015 0 0.004" size="0.001"/>
          <site name="t2_2b" pos="0.003 0 -0.004" size="0.001"/>
          <site name="t2_i" pos="0.015 0 -0.004" size="0.001"/>
          <site name="t3_1b" pos="0.003 0 -0.0048" size="0.001"/>
          <site name="t3_i" pos="0.015 0 -0.0048" size="0.001"/>
          <site name="t6_1b" pos="0.003 0 0.012" size="0.001"/>
          <site name="t6_i" pos="0.015 0 0.012" size="0.001"/>
          <site name="t7_2b" pos="0.003 0 0.002" size="0.001"/>
          <site name="t7_i" pos="0.015 0 0.002" size="0.001"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="t1"><site site="t1_o"/><site site="t1_0a"/><site site="t1_0b"/><site site="t1_1a"/><site site="t1_1b"/><site site="t1_2a"/><site site="t1_2b"/><site site="t1_i"/></spatial>
    <spatial name="t2"><site site="t2_o"/><site site="t2_0a"/><site site="t2_0b"/><site site="t2_1a"/><site site="t2_1b"/><site site="t2_2a"/><site site="t2_2b"/><site site="t2_i"/></spatial>
    <spatial name="t3"><site site="t3_o"/><site site="t3_0a"/><site site="t3_0b"/><site site="t3_1a"/><site site="t3_1b"/><site site="t3_i"/></spatial>
    <spatial name="t4"><site site="t4_o"/><site site="t4_0a"/><site site="t4_0b"/><site site="t4_1a"/><site site="t4_1b"/><site site="t4_i"/></spatial>
    <spatial name="t5"><site site="t5_o"/><site site="t5_0a"/><site site="t5_0b"/><site site="t5_1a"/><site site="t5_1b"/><site site="t5_i"/></spatial>
    <spatial name="t6"><site site="t6_o"/><site site="t6_0a"/><site site="t6_0b"/><site site="t6_1a"/><site site="t6_1b"/><site site="t6_i"/></spatial>
    <spatial name="t7"><site site="t7_o"/><site site="t7_0a"/><site site="t7_0b"/><site site="t7_1a"/><site site="t7_1b"/><site site="t7_2a"/><site site="t7_2b"/><site site="t7_i"/></spatial>
  </tendon>
  <actuator>
    <motor name="t1" tendon="t1" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t2" tendon="t2" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t3" tendon="t3" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t4" tendon="t4" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t5" tendon="t5" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t6" tendon="t6" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
    <motor name="t7" tendon="t7" gear="-1" ctrllimited="true" ctrlrange="0 1"/>
  </actuator>
</mujoco>
