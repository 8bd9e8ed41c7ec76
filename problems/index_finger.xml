<!-- An index finger: 4 joints (MCP abduction and flexion, PIP, DIP) and 7 muscles on fixed tendons
     (constant moment arms, in metres, of the order measured for the human index finger; flexion and
     abduction positive). A muscle's length is L = sum(coef_i q_i); it pulls with torque -coef_i per
     newton, so coef = -moment arm. Peak forces (N) are the muscles' `force`. The site "tip" is the
     fingertip. Used by docs/forces.md and benchmarks/bench_forces.py. -->
<mujoco model="index_finger">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 0"/>
  <default><geom rgba="0.85 0.7 0.6 1" density="1000"/></default>
  <worldbody>
    <body name="proximal" pos="0 0 0">
      <joint name="mcp_aa" type="hinge" axis="0 0 1" range="-0.35 0.35"/>
      <joint name="mcp_fe" type="hinge" axis="0 1 0" range="-0.2 1.4"/>
      <geom type="capsule" fromto="0 0 0 0.045 0 0" size="0.009"/>
      <body name="middle" pos="0.045 0 0">
        <joint name="pip" type="hinge" axis="0 1 0" range="0 1.6"/>
        <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.008"/>
        <body name="distal" pos="0.025 0 0">
          <joint name="dip" type="hinge" axis="0 1 0" range="0 1.2"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 0" size="0.007"/>
          <site name="tip" pos="0.02 0 0" size="0.002"/>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="FDP"><joint joint="mcp_aa" coef="-0.0005"/><joint joint="mcp_fe" coef="-0.0111"/><joint joint="pip" coef="-0.0079"/><joint joint="dip" coef="-0.0041"/></fixed>
    <fixed name="FDS"><joint joint="mcp_aa" coef="0.0005"/><joint joint="mcp_fe" coef="-0.0121"/><joint joint="pip" coef="-0.0062"/></fixed>
    <fixed name="EIP"><joint joint="mcp_aa" coef="0.0005"/><joint joint="mcp_fe" coef="0.0086"/><joint joint="pip" coef="0.0027"/><joint joint="dip" coef="0.0020"/></fixed>
    <fixed name="EDC"><joint joint="mcp_aa" coef="-0.0006"/><joint joint="mcp_fe" coef="0.0088"/><joint joint="pip" coef="0.0028"/><joint joint="dip" coef="0.0022"/></fixed>
    <fixed name="LUM"><joint joint="mcp_aa" coef="-0.0053"/><joint joint="mcp_fe" coef="-0.0050"/><joint joint="pip" coef="0.0023"/><joint joint="dip" coef="0.0015"/></fixed>
    <fixed name="DI"><joint joint="mcp_aa" coef="-0.0061"/><joint joint="mcp_fe" coef="-0.0037"/><joint joint="pip" coef="0.0015"/><joint joint="dip" coef="0.0010"/></fixed>
    <fixed name="PI"><joint joint="mcp_aa" coef="0.0050"/><joint joint="mcp_fe" coef="-0.0060"/><joint joint="pip" coef="0.0012"/><joint joint="dip" coef="0.0008"/></fixed>
  </tendon>
  <actuator>
    <muscle name="FDP" tendon="FDP" force="86"/>
    <muscle name="FDS" tendon="FDS" force="62"/>
    <muscle name="EIP" tendon="EIP" force="22"/>
    <muscle name="EDC" tendon="EDC" force="23"/>
    <muscle name="LUM" tendon="LUM" force="9"/>
    <muscle name="DI" tendon="DI" force="57"/>
    <muscle name="PI" tendon="PI" force="31"/>
  </actuator>
  <keyframe>
    <key name="pinch" qpos="0 0.6 0.8 0.4"/>
  </keyframe>
</mujoco>
