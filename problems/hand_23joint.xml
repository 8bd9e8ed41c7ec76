<!-- hand-like model: 23 hinge joints (wrist 2, thumb 5, fingers 4 each), 39 muscles on spatial tendons through sites. Written by problems/make_hand.py. -->
<mujoco model="hand_23joint">
  <compiler angle="radian"/>
  <option timestep="0.002" gravity="0 0 0"/>
  <default><geom rgba="0.8 0.7 0.6 1" density="1000"/><site rgba="0.2 0.2 0.9 1"/><tendon width="0.0008" rgba="0.9 0.2 0.2 1"/></default>
  <worldbody>
    <geom type="capsule" fromto="-0.2 0 0 -0.01 0 0" size="0.02"/>
    <site name="FDP_index_o" pos="-0.06 0.009 -0.006" size="0.001"/>
    <site name="FDP_index_0a" pos="-0.003 0.009 -0.006" size="0.001"/>
    <site name="FDS_index_o" pos="-0.06 0.009 -0.0078" size="0.001"/>
    <site name="FDS_index_0a" pos="-0.003 0.009 -0.0078" size="0.001"/>
    <site name="EDC_index_o" pos="-0.06 0.009 0.006" size="0.001"/>
    <site name="EDC_index_0a" pos="-0.003 0.009 0.006" size="0.001"/>
    <site name="FDP_middle_o" pos="-0.06 0.003 -0.006" size="0.001"/>
    <site name="FDP_middle_0a" pos="-0.003 0.003 -0.006" size="0.001"/>
    <site name="FDS_middle_o" pos="-0.06 0.003 -0.0078" size="0.001"/>
    <site name="FDS_middle_0a" pos="-0.003 0.003 -0.0078" size="0.001"/>
    <site name="EDC_middle_o" pos="-0.06 0.003 0.006" size="0.001"/>
    <site name="EDC_middle_0a" pos="-0.003 0.003 0.006" size="0.001"/>
    <site name="FDP_ring_o" pos="-0.06 -0.003 -0.006" size="0.001"/>
    <site name="FDP_ring_0a" pos="-0.003 -0.003 -0.006" size="0.001"/>
    <site name="FDS_ring_o" pos="-0.06 -0.003 -0.0078" size="0.001"/>
    <site name="FDS_ring_0a" pos="-0.003 -0.003 -0.0078" size="0.001"/>
    <site name="EDC_ring_o" pos="-0.06 -0.003 0.006" size="0.001"/>
    <site name="EDC_ring_0a" pos="-0.003 -0.003 0.006" size="0.001"/>
    <site name="FDP_little_o" pos="-0.06 -0.009 -0.006" size="0.001"/>
    <site name="FDP_little_0a" pos="-0.003 -0.009 -0.006" size="0.001"/>
    <site name="FDS_little_o" pos="-0.06 -0.009 -0.0078" size="0.001"/>
    <site name="FDS_little_0a" pos="-0.003 -0.009 -0.0078" size="0.001"/>
    <site name="EDC_little_o" pos="-0.06 -0.009 0.006" size="0.001"/>
    <site name="EDC_little_0a" pos="-0.003 -0.009 0.006" size="0.001"/>
    <site name="FPL_o" pos="-0.06 0.01 -0.006" size="0.001"/>
    <site name="FPL_0a" pos="-0.003 0.005 -0.006" size="0.001"/>
    <site name="EPL_o" pos="-0.06 0.015 0.006" size="0.001"/>
    <site name="EPL_0a" pos="-0.003 0.01 0.006" size="0.001"/>
    <site name="EPB_o" pos="-0.06 0.02 0.0048" size="0.001"/>
    <site name="EPB_0a" pos="-0.003 0.012 0.0048" size="0.001"/>
    <site name="APL_o" pos="-0.06 0.025 0.0018" size="0.001"/>
    <site name="APL_0a" pos="-0.003 0.015 0.003" size="0.001"/>
    <site name="FCR_o" pos="-0.06 0.01 -0.009" size="0.001"/>
    <site name="FCR_0a" pos="-0.003 0.012 -0.009" size="0.001"/>
    <site name="FCU_o" pos="-0.06 -0.02 -0.009" size="0.001"/>
    <site name="FCU_0a" pos="-0.003 -0.022 -0.009" size="0.001"/>
    <site name="ECRL_o" pos="-0.06 0.02 0.009" size="0.001"/>
    <site name="ECRL_0a" pos="-0.003 0.022 0.009" size="0.001"/>
    <site name="ECRB_o" pos="-0.06 0.01 0.0096" size="0.001"/>
    <site name="ECRB_0a" pos="-0.003 0.008 0.0096" size="0.001"/>
    <site name="ECU_o" pos="-0.06 -0.02 0.009" size="0.001"/>
    <site name="ECU_0a" pos="-0.003 -0.022 0.0084" size="0.001"/>
    <site name="EIP_o" pos="-0.06 0.012 0.0066" size="0.001"/>
    <site name="EIP_0a" pos="-0.003 0.012 0.0066" size="0.001"/>
    <site name="EDM_o" pos="-0.06 -0.012 0.0066" size="0.001"/>
    <site name="EDM_0a" pos="-0.003 -0.012 0.0066" size="0.001"/>
    <body name="palm" pos="0 0 0">
      <joint name="wrist_flex" type="hinge" axis="0 1 0" range="-1.2 1.2"/>
      <joint name="wrist_dev" type="hinge" axis="0 0 1" range="-0.4 0.6"/>
      <geom type="capsule" fromto="0 0 0 0.08 0 0" size="0.012"/>
      <site name="FDP_index_0b" pos="0.003 0.009 -0.006" size="0.001"/>
      <site name="FDP_index_1a" pos="0.082 0.027 -0.006" size="0.001"/>
      <site name="FDS_index_0b" pos="0.003 0.009 -0.0078" size="0.001"/>
      <site name="FDS_index_1a" pos="0.082 0.027 -0.0072" size="0.001"/>
      <site name="EDC_index_0b" pos="0.003 0.009 0.006" size="0.001"/>
      <site name="EDC_index_1a" pos="0.082 0.027 0.0048" size="0.001"/>
      <site name="LUM_index_o" pos="0.03 0.027 -0.003" size="0.001"/>
      <site name="LUM_index_0a" pos="0.082 0.0282 -0.003" size="0.001"/>
      <site name="DI_index_o" pos="0.03 0.027 -0.0012" size="0.001"/>
      <site name="DI_index_0a" pos="0.082 0.0324 -0.0018" size="0.001"/>
      <site name="PI_index_o" pos="0.03 0.027 -0.0012" size="0.001"/>
      <site name="PI_index_0a" pos="0.082 0.0216 -0.0018" size="0.001"/>
      <site name="FDP_middle_0b" pos="0.003 0.003 -0.006" size="0.001"/>
      <site name="FDP_middle_1a" pos="0.082 0.009 -0.006" size="0.001"/>
      <site name="FDS_middle_0b" pos="0.003 0.003 -0.0078" size="0.001"/>
      <site name="FDS_middle_1a" pos="0.082 0.009 -0.0072" size="0.001"/>
      <site name="EDC_middle_0b" pos="0.003 0.003 0.006" size="0.001"/>
      <site name="EDC_middle_1a" pos="0.082 0.009 0.0048" size="0.001"/>
      <site name="LUM_middle_o" pos="0.03 0.009 -0.003" size="0.001"/>
      <site name="LUM_middle_0a" pos="0.082 0.0102 -0.003" size="0.001"/>
      <site name="DI_middle_o" pos="0.03 0.009 -0.0012" size="0.001"/>
      <site name="DI_middle_0a" pos="0.082 0.0144 -0.0018" size="0.001"/>
      <site name="PI_middle_o" pos="0.03 0.009 -0.0012" size="0.001"/>
      <site name="PI_middle_0a" pos="0.082 0.0036 -0.0018" size="0.001"/>
      <site name="FDP_ring_0b" pos="0.003 -0.003 -0.006" size="0.001"/>
      <site name="FDP_ring_1a" pos="0.082 -0.009 -0.006" size="0.001"/>
      <site name="FDS_ring_0b" pos="0.003 -0.003 -0.0078" size="0.001"/>
      <site name="FDS_ring_1a" pos="0.082 -0.009 -0.0072" size="0.001"/>
      <site name="EDC_ring_0b" pos="0.003 -0.003 0.006" size="0.001"/>
      <site name="EDC_ring_1a" pos="0.082 -0.009 0.0048" size="0.001"/>
      <site name="LUM_ring_o" pos="0.03 -0.009 -0.003" size="0.001"/>
      <site name="LUM_ring_0a" pos="0.082 -0.0078 -0.003" size="0.001"/>
      <site name="DI_ring_o" pos="0.03 -0.009 -0.0012" size="0.001"/>
      <site name="DI_ring_0a" pos="0.082 -0.0036 -0.0018" size="0.001"/>
      <site name="PI_ring_o" pos="0.03 -0.009 -0.0012" size="0.001"/>
      <site name="PI_ring_0a" pos="0.082 -0.0144 -0.0018" size="0.001"/>
      <site name="FDP_little_0b" pos="0.003 -0.009 -0.006" size="0.001"/>
      <site name="FDP_little_1a" pos="0.082 -0.027 -0.006" size="0.001"/>
      <site name="FDS_little_0b" pos="0.003 -0.009 -0.0078" size="0.001"/>
      <site name="FDS_little_1a" pos="0.082 -0.027 -0.0072" size="0.001"/>
      <site name="EDC_little_0b" pos="0.003 -0.009 0.006" size="0.001"/>
      <site name="EDC_little_1a" pos="0.082 -0.027 0.0048" size="0.001"/>
      <site name="LUM_little_o" pos="0.03 -0.027 -0.003" size="0.001"/>
      <site name="LUM_little_0a" pos="0.082 -0.0258 -0.003" size="0.001"/>
      <site name="DI_little_o" pos="0.03 -0.027 -0.0012" size="0.001"/>
      <site name="DI_little_0a" pos="0.082 -0.0216 -0.0018" size="0.001"/>
      <site name="PI_little_o" pos="0.03 -0.027 -0.0012" size="0.001"/>
      <site name="PI_little_0a" pos="0.082 -0.0324 -0.0018" size="0.001"/>
      <site name="FPL_0b" pos="0.003 0.005 -0.006" size="0.001"/>
      <site name="FPL_1a" pos="0.017 0.03 -0.0148" size="0.001"/>
      <site name="EPL_0b" pos="0.003 0.01 0.006" size="0.001"/>
      <site name="EPL_1a" pos="0.017 0.027 -0.0052" size="0.001"/>
      <site name="EPB_0b" pos="0.003 0.012 0.0048" size="0.001"/>
      <site name="EPB_1a" pos="0.017 0.0312 -0.0058" size="0.001"/>
      <site name="APL_0b" pos="0.003 0.015 0.003" size="0.001"/>
      <site name="APL_1a" pos="0.017 0.0354 -0.0082" size="0.001"/>
      <site name="APB_o" pos="0.03 0.03 -0.0048" size="0.001"/>
      <site name="APB_0a" pos="0.017 0.0348 -0.0136" size="0.001"/>
      <site name="FPB_o" pos="0.03 0.02 -0.006" size="0.001"/>
      <site name="FPB_0a" pos="0.017 0.0312 -0.0154" size="0.001"/>
      <site name="OP_o" pos="0.03 0 -0.006" size="0.001"/>
      <site name="OP_0a" pos="0.017 0.0258 -0.0148" size="0.001"/>
      <site name="ADP_o" pos="0.03 -0.01 -0.0036" size="0.001"/>
      <site name="ADP_0a" pos="0.017 0.024 -0.0118" size="0.001"/>
      <site name="FCR_0b" pos="0.003 0.012 -0.009" size="0.001"/>
      <site name="FCR_i" pos="0.048 0.012 -0.009" size="0.001"/>
      <site name="FCU_0b" pos="0.003 -0.022 -0.009" size="0.001"/>
      <site name="FCU_i" pos="0.048 -0.022 -0.009" size="0.001"/>
      <site name="ECRL_0b" pos="0.003 0.022 0.009" size="0.001"/>
      <site name="ECRL_i" pos="0.048 0.022 0.009" size="0.001"/>
      <site name="ECRB_0b" pos="0.003 0.008 0.0096" size="0.001"/>
      <site name="ECRB_i" pos="0.048 0.008 0.0096" size="0.001"/>
      <site name="ECU_0b" pos="0.003 -0.022 0.0084" size="0.001"/>
      <site name="ECU_i" pos="0.048 -0.022 0.0084" size="0.001"/>
      <site name="EIP_0b" pos="0.003 0.012 0.0066" size="0.001"/>
      <site name="EIP_1a" pos="0.082 0.0276 0.0054" size="0.001"/>
      <site name="EDM_0b" pos="0.003 -0.012 0.0066" size="0.001"/>
      <site name="EDM_1a" pos="0.082 -0.0276 0.0054" size="0.001"/>
      <body name="index_prox" pos="0.085 0.027 0">
        <joint name="index_abd" type="hinge" axis="0 0 1" range="-0.35 0.35"/>
        <joint name="index_mcp" type="hinge" axis="0 1 0" range="-0.3 1.57"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.007"/>
        <site name="FDP_index_1b" pos="0.003 0 -0.006" size="0.001"/>
        <site name="FDP_index_2a" pos="0.037 0 -0.0036" size="0.001"/>
        <site name="FDS_index_1b" pos="0.003 0 -0.0072" size="0.001"/>
        <site name="FDS_index_2a" pos="0.037 0 -0.006" size="0.001"/>
        <site name="EDC_index_1b" pos="0.003 0 0.0048" size="0.001"/>
        <site name="EDC_index_2a" pos="0.037 0 0.003" size="0.001"/>
        <site name="LUM_index_0b" pos="0.003 0.0012 -0.003" size="0.001"/>
        <site name="LUM_index_1a" pos="0.037 0 0.0012" size="0.001"/>
        <site name="DI_index_0b" pos="0.003 0.0054 -0.0018" size="0.001"/>
        <site name="DI_index_i" pos="0.024 0.0054 -0.0018" size="0.001"/>
        <site name="PI_index_0b" pos="0.003 -0.0054 -0.0018" size="0.001"/>
        <site name="PI_index_i" pos="0.024 -0.0054 -0.0018" size="0.001"/>
        <site name="EIP_1b" pos="0.003 0.0006 0.0054" size="0.001"/>
        <site name="EIP_2a" pos="0.037 0 0.003" size="0.001"/>
        <body name="index_mid" pos="0.04 0 0">
          <joint name="index_pip" type="hinge" axis="0 1 0" range="0 1.75"/>
          <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.007"/>
          <site name="FDP_index_2b" pos="0.003 0 -0.0036" size="0.001"/>
          <site name="FDP_index_3a" pos="0.022 0 -0.0048" size="0.001"/>
          <site name="FDS_index_2b" pos="0.003 0 -0.006" size="0.001"/>
          <site name="FDS_index_i" pos="0.015 0 -0.006" size="0.001"/>
          <site name="EDC_index_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EDC_index_3a" pos="0.022 0 0.0018" size="0.001"/>
          <site name="LUM_index_1b" pos="0.003 0 0.0012" size="0.001"/>
          <site name="LUM_index_2a" pos="0.022 0 0.003" size="0.001"/>
          <site name="EIP_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EIP_3a" pos="0.022 0 0.0024" size="0.001"/>
          <body name="index_dist" pos="0.025 0 0">
            <joint name="index_dip" type="hinge" axis="0 1 0" range="0 1.4"/>
            <geom type="capsule" fromto="0 0 0 0.02 0 0" size="0.007"/>
            <site name="FDP_index_3b" pos="0.003 0 -0.0048" size="0.001"/>
            <site name="FDP_index_i" pos="0.012 0 -0.0048" size="0.001"/>
            <site name="EDC_index_3b" pos="0.003 0 0.0018" size="0.001"/>
            <site name="EDC_index_i" pos="0.012 0 0.0018" size="0.001"/>
            <site name="LUM_index_2b" pos="0.003 0 0.003" size="0.001"/>
            <site name="LUM_index_i" pos="0.012 0 0.003" size="0.001"/>
            <site name="EIP_3b" pos="0.003 0 0.0024" size="0.001"/>
            <site name="EIP_i" pos="0.012 0 0.0024" size="0.001"/>
          </body>
        </body>
      </body>
      <body name="middle_prox" pos="0.085 0.009 0">
        <joint name="middle_abd" type="hinge" axis="0 0 1" range="-0.35 0.35"/>
        <joint name="middle_mcp" type="hinge" axis="0 1 0" range="-0.3 1.57"/>
        <geom type="capsule" fromto="0 0 0 0.045 0 0" size="0.007"/>
        <site name="FDP_middle_1b" pos="0.003 0 -0.006" size="0.001"/>
        <site name="FDP_middle_2a" pos="0.042 0 -0.0036" size="0.001"/>
        <site name="FDS_middle_1b" pos="0.003 0 -0.0072" size="0.001"/>
        <site name="FDS_middle_2a" pos="0.042 0 -0.006" size="0.001"/>
        <site name="EDC_middle_1b" pos="0.003 0 0.0048" size="0.001"/>
        <site name="EDC_middle_2a" pos="0.042 0 0.003" size="0.001"/>
        <site name="LUM_middle_0b" pos="0.003 0.0012 -0.003" size="0.001"/>
        <site name="LUM_middle_1a" pos="0.042 0 0.0012" size="0.001"/>
        <site name="DI_middle_0b" pos="0.003 0.0054 -0.0018" size="0.001"/>
        <site name="DI_middle_i" pos="0.027 0.0054 -0.0018" size="0.001"/>
        <site name="PI_middle_0b" pos="0.003 -0.0054 -0.0018" size="0.001"/>
        <site name="PI_middle_i" pos="0.027 -0.0054 -0.0018" size="0.001"/>
        <body name="middle_mid" pos="0.045 0 0">
          <joint name="middle_pip" type="hinge" axis="0 1 0" range="0 1.75"/>
          <geom type="capsule" fromto="0 0 0 0.028 0 0" size="0.007"/>
          <site name="FDP_middle_2b" pos="0.003 0 -0.0036" size="0.001"/>
          <site name="FDP_middle_3a" pos="0.025 0 -0.0048" size="0.001"/>
          <site name="FDS_middle_2b" pos="0.003 0 -0.006" size="0.001"/>
          <site name="FDS_middle_i" pos="0.0168 0 -0.006" size="0.001"/>
          <site name="EDC_middle_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EDC_middle_3a" pos="0.025 0 0.0018" size="0.001"/>
          <site name="LUM_middle_1b" pos="0.003 0 0.0012" size="0.001"/>
          <site name="LUM_middle_2a" pos="0.025 0 0.003" size="0.001"/>
          <body name="middle_dist" pos="0.028 0 0">
            <joint name="middle_dip" type="hinge" axis="0 1 0" range="0 1.4"/>
            <geom type="capsule" fromto="0 0 0 0.022 0 0" size="0.007"/>
            <site name="FDP_middle_3b" pos="0.003 0 -0.0048" size="0.001"/>
            <site name="FDP_middle_i" pos="0.0132 0 -0.0048" size="0.001"/>
            <site name="EDC_middle_3b" pos="0.003 0 0.0018" size="0.001"/>
            <site name="EDC_middle_i" pos="0.0132 0 0.0018" size="0.001"/>
            <site name="LUM_middle_2b" pos="0.003 0 0.003" size="0.001"/>
            <site name="LUM_middle_i" pos="0.0132 0 0.003" size="0.001"/>
          </body>
        </body>
      </body>
      <body name="ring_prox" pos="0.085 -0.009 0">
        <joint name="ring_abd" type="hinge" axis="0 0 1" range="-0.35 0.35"/>
        <joint name="ring_mcp" type="hinge" axis="0 1 0" range="-0.3 1.57"/>
        <geom type="capsule" fromto="0 0 0 0.042 0 0" size="0.007"/>
        <site name="FDP_ring_1b" pos="0.003 0 -0.006" size="0.001"/>
        <site name="FDP_ring_2a" pos="0.039 0 -0.0036" size="0.001"/>
        <site name="FDS_ring_1b" pos="0.003 0 -0.0072" size="0.001"/>
        <site name="FDS_ring_2a" pos="0.039 0 -0.006" size="0.001"/>
        <site name="EDC_ring_1b" pos="0.003 0 0.0048" size="0.001"/>
        <site name="EDC_ring_2a" pos="0.039 0 0.003" size="0.001"/>
        <site name="LUM_ring_0b" pos="0.003 0.0012 -0.003" size="0.001"/>
        <site name="LUM_ring_1a" pos="0.039 0 0.0012" size="0.001"/>
        <site name="DI_ring_0b" pos="0.003 0.0054 -0.0018" size="0.001"/>
        <site name="DI_ring_i" pos="0.0252 0.0054 -0.0018" size="0.001"/>
        <site name="PI_ring_0b" pos="0.003 -0.0054 -0.0018" size="0.001"/>
        <site name="PI_ring_i" pos="0.0252 -0.0054 -0.0018" size="0.001"/>
        <body name="ring_mid" pos="0.042 0 0">
          <joint name="ring_pip" type="hinge" axis="0 1 0" range="0 1.75"/>
          <geom type="capsule" fromto="0 0 0 0.026 0 0" size="0.007"/>
          <site name="FDP_ring_2b" pos="0.003 0 -0.0036" size="0.001"/>
          <site name="FDP_ring_3a" pos="0.023 0 -0.0048" size="0.001"/>
          <site name="FDS_ring_2b" pos="0.003 0 -0.006" size="0.001"/>
          <site name="FDS_ring_i" pos="0.0156 0 -0.006" size="0.001"/>
          <site name="EDC_ring_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EDC_ring_3a" pos="0.023 0 0.0018" size="0.001"/>
          <site name="LUM_ring_1b" pos="0.003 0 0.0012" size="0.001"/>
          <site name="LUM_ring_2a" pos="0.023 0 0.003" size="0.001"/>
          <body name="ring_dist" pos="0.026 0 0">
            <joint name="ring_dip" type="hinge" axis="0 1 0" range="0 1.4"/>
            <geom type="capsule" fromto="0 0 0 0.021 0 0" size="0.007"/>
            <site name="FDP_ring_3b" pos="0.003 0 -0.0048" size="0.001"/>
            <site name="FDP_ring_i" pos="0.0126 0 -0.0048" size="0.001"/>
            <site name="EDC_ring_3b" pos="0.003 0 0.0018" size="0.001"/>
            <site name="EDC_ring_i" pos="0.0126 0 0.0018" size="0.001"/>
            <site name="LUM_ring_2b" pos="0.003 0 0.003" size="0.001"/>
            <site name="LUM_ring_i" pos="0.0126 0 0.003" size="0.001"/>
          </body>
        </body>
      </body>
      <body name="little_prox" pos="0.085 -0.027 0">
        <joint name="little_abd" type="hinge" axis="0 0 1" range="-0.35 0.35"/>
        <joint name="little_mcp" type="hinge" axis="0 1 0" range="-0.3 1.57"/>
        <geom type="capsule" fromto="0 0 0 0.033 0 0" size="0.007"/>
        <site name="FDP_little_1b" pos="0.003 0 -0.006" size="0.001"/>
        <site name="FDP_little_2a" pos="0.03 0 -0.0036" size="0.001"/>
        <site name="FDS_little_1b" pos="0.003 0 -0.0072" size="0.001"/>
        <site name="FDS_little_2a" pos="0.03 0 -0.006" size="0.001"/>
        <site name="EDC_little_1b" pos="0.003 0 0.0048" size="0.001"/>
        <site name="EDC_little_2a" pos="0.03 0 0.003" size="0.001"/>
        <site name="LUM_little_0b" pos="0.003 0.0012 -0.003" size="0.001"/>
        <site name="LUM_little_1a" pos="0.03 0 0.0012" size="0.001"/>
        <site name="DI_little_0b" pos="0.003 0.0054 -0.0018" size="0.001"/>
        <site name="DI_little_i" pos="0.0198 0.0054 -0.0018" size="0.001"/>
        <site name="PI_little_0b" pos="0.003 -0.0054 -0.0018" size="0.001"/>
        <site name="PI_little_i" pos="0.0198 -0.0054 -0.0018" size="0.001"/>
        <site name="EDM_1b" pos="0.003 -0.0006 0.0054" size="0.001"/>
        <site name="EDM_2a" pos="0.03 0 0.003" size="0.001"/>
        <body name="little_mid" pos="0.033 0 0">
          <joint name="little_pip" type="hinge" axis="0 1 0" range="0 1.75"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 0" size="0.007"/>
          <site name="FDP_little_2b" pos="0.003 0 -0.0036" size="0.001"/>
          <site name="FDP_little_3a" pos="0.017 0 -0.0048" size="0.001"/>
          <site name="FDS_little_2b" pos="0.003 0 -0.006" size="0.001"/>
          <site name="FDS_little_i" pos="0.012 0 -0.006" size="0.001"/>
          <site name="EDC_little_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EDC_little_3a" pos="0.017 0 0.0018" size="0.001"/>
          <site name="LUM_little_1b" pos="0.003 0 0.0012" size="0.001"/>
          <site name="LUM_little_2a" pos="0.017 0 0.003" size="0.001"/>
          <site name="EDM_2b" pos="0.003 0 0.003" size="0.001"/>
          <site name="EDM_3a" pos="0.017 0 0.0024" size="0.001"/>
          <body name="little_dist" pos="0.02 0 0">
            <joint name="little_dip" type="hinge" axis="0 1 0" range="0 1.4"/>
            <geom type="capsule" fromto="0 0 0 0.018 0 0" size="0.007"/>
            <site name="FDP_little_3b" pos="0.003 0 -0.0048" size="0.001"/>
            <site name="FDP_little_i" pos="0.0108 0 -0.0048" size="0.001"/>
            <site name="EDC_little_3b" pos="0.003 0 0.0018" size="0.001"/>
            <site name="EDC_little_i" pos="0.0108 0 0.0018" size="0.001"/>
            <site name="LUM_little_2b" pos="0.003 0 0.003" size="0.001"/>
            <site name="LUM_little_i" pos="0.0108 0 0.003" size="0.001"/>
            <site name="EDM_3b" pos="0.003 0 0.0024" size="0.001"/>
            <site name="EDM_i" pos="0.0108 0 0.0024" size="0.001"/>
          </body>
        </body>
      </body>
      <body name="thumb_meta" pos="0.02 0.03 -0.01">
        <joint name="thumb_cmc_abd" type="hinge" axis="0 0 1" range="-0.6 0.6"/>
        <joint name="thumb_cmc_flex" type="hinge" axis="0 1 0" range="-0.5 0.8"/>
        <geom type="capsule" fromto="0 0 0 0.04 0 0" size="0.007"/>
        <site name="FPL_1b" pos="0.003 0 -0.0048" size="0.001"/>
        <site name="FPL_2a" pos="0.037 0 -0.0048" size="0.001"/>
        <site name="EPL_1b" pos="0.003 -0.003 0.0048" size="0.001"/>
        <site name="EPL_2a" pos="0.037 0 0.0036" size="0.001"/>
        <site name="EPB_1b" pos="0.003 0.0012 0.0042" size="0.001"/>
        <site name="EPB_2a" pos="0.037 0 0.0036" size="0.001"/>
        <site name="APL_1b" pos="0.003 0.0054 0.0018" size="0.001"/>
        <site name="APL_i" pos="0.024 0.0054 0.0018" size="0.001"/>
        <site name="APB_0b" pos="0.003 0.0048 -0.0036" size="0.001"/>
        <site name="APB_1a" pos="0.037 0.003 -0.003" size="0.001"/>
        <site name="FPB_0b" pos="0.003 0.0012 -0.0054" size="0.001"/>
        <site name="FPB_1a" pos="0.037 0.0006 -0.0048" size="0.001"/>
        <site name="OP_0b" pos="0.003 -0.0042 -0.0048" size="0.001"/>
        <site name="OP_i" pos="0.024 -0.0042 -0.0048" size="0.001"/>
        <site name="ADP_0b" pos="0.003 -0.006 -0.0018" size="0.001"/>
        <site name="ADP_1a" pos="0.037 -0.0036 -0.0024" size="0.001"/>
        <body name="thumb_prox" pos="0.04 0 0">
          <joint name="thumb_mcp_abd" type="hinge" axis="0 0 1" range="-0.3 0.3"/>
          <joint name="thumb_mcp_flex" type="hinge" axis="0 1 0" range="-0.2 1"/>
          <geom type="capsule" fromto="0 0 0 0.03 0 0" size="0.007"/>
          <site name="FPL_2b" pos="0.003 0 -0.0048" size="0.001"/>
          <site name="FPL_3a" pos="0.027 0 -0.0036" size="0.001"/>
          <site name="EPL_2b" pos="0.003 0 0.0036" size="0.001"/>
          <site name="EPL_3a" pos="0.027 0 0.003" size="0.001"/>
          <site name="EPB_2b" pos="0.003 0 0.0036" size="0.001"/>
          <site name="EPB_i" pos="0.018 0 0.0036" size="0.001"/>
          <site name="APB_1b" pos="0.003 0.003 -0.003" size="0.001"/>
          <site name="APB_i" pos="0.018 0.003 -0.003" size="0.001"/>
          <site name="FPB_1b" pos="0.003 0.0006 -0.0048" size="0.001"/>
          <site name="FPB_i" pos="0.018 0.0006 -0.0048" size="0.001"/>
          <site name="ADP_1b" pos="0.003 -0.0036 -0.0024" size="0.001"/>
          <site name="ADP_i" pos="0.018 -0.0036 -0.0024" size="0.001"/>
          <body name="thumb_dist" pos="0.03 0 0">
            <joint name="thumb_ip" type="hinge" axis="0 1 0" range="-0.3 1.3"/>
            <geom type="capsule" fromto="0 0 0 0.025 0 0" size="0.007"/>
            <site name="FPL_3b" pos="0.003 0 -0.0036" size="0.001"/>
            <site name="FPL_i" pos="0.015 0 -0.0036" size="0.001"/>
            <site name="EPL_3b" pos="0.003 0 0.003" size="0.001"/>
            <site name="EPL_i" pos="0.015 0 0.003" size="0.001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="FDP_index"><site site="FDP_index_o"/><site site="FDP_index_0a"/><site site="FDP_index_0b"/><site site="FDP_index_1a"/><site site="FDP_index_1b"/><site site="FDP_index_2a"/><site site="FDP_index_2b"/><site site="FDP_index_3a"/><site site="FDP_index_3b"/><site site="FDP_index_i"/></spatial>
    <spatial name="FDS_index"><site site="FDS_index_o"/><site site="FDS_index_0a"/><site site="FDS_index_0b"/><site site="FDS_index_1a"/><site site="FDS_index_1b"/><site site="FDS_index_2a"/><site site="FDS_index_2b"/><site site="FDS_index_i"/></spatial>
    <spatial name="EDC_index"><site site="EDC_index_o"/><site site="EDC_index_0a"/><site site="EDC_index_0b"/><site site="EDC_index_1a"/><site site="EDC_index_1b"/><site site="EDC_index_2a"/><site site="EDC_index_2b"/><site site="EDC_index_3a"/><site site="EDC_index_3b"/><site site="EDC_index_i"/></spatial>
    <spatial name="LUM_index"><site site="LUM_index_o"/><site site="LUM_index_0a"/><site site="LUM_index_0b"/><site site="LUM_index_1a"/><site site="LUM_index_1b"/><site site="LUM_index_2a"/><site site="LUM_index_2b"/><site site="LUM_index_i"/></spatial>
    <spatial name="DI_index"><site site="DI_index_o"/><site site="DI_index_0a"/><site site="DI_index_0b"/><site site="DI_index_i"/></spatial>
    <spatial name="PI_index"><site site="PI_index_o"/><site site="PI_index_0a"/><site site="PI_index_0b"/><site site="PI_index_i"/></spatial>
    <spatial name="FDP_middle"><site site="FDP_middle_o"/><site site="FDP_middle_0a"/><site site="FDP_middle_0b"/><site site="FDP_middle_1a"/><site site="FDP_middle_1b"/><site site="FDP_middle_2a"/><site site="FDP_middle_2b"/><site site="FDP_middle_3a"/><site site="FDP_middle_3b"/><site site="FDP_middle_i"/></spatial>
    <spatial name="FDS_middle"><site site="FDS_middle_o"/><site site="FDS_middle_0a"/><site site="FDS_middle_0b"/><site site="FDS_middle_1a"/><site site="FDS_middle_1b"/><site site="FDS_middle_2a"/><site site="FDS_middle_2b"/><site site="FDS_middle_i"/></spatial>
    <spatial name="EDC_middle"><site site="EDC_middle_o"/><site site="EDC_middle_0a"/><site site="EDC_middle_0b"/><site site="EDC_middle_1a"/><site site="EDC_middle_1b"/><site site="EDC_middle_2a"/><site site="EDC_middle_2b"/><site site="EDC_middle_3a"/><site site="EDC_middle_3b"/><site site="EDC_middle_i"/></spatial>
    <spatial name="LUM_middle"><site site="LUM_middle_o"/><site site="LUM_middle_0a"/><site site="LUM_middle_0b"/><site site="LUM_middle_1a"/><site site="LUM_middle_1b"/><site site="LUM_middle_2a"/><site site="LUM_middle_2b"/><site site="LUM_middle_i"/></spatial>
    <spatial name="DI_middle"><site site="DI_middle_o"/><site site="DI_middle_0a"/><site site="DI_middle_0b"/><site site="DI_middle_i"/></spatial>
    <spatial name="PI_middle"><site site="PI_middle_o"/><site site="PI_middle_0a"/><site site="PI_middle_0b"/><site site="PI_middle_i"/></spatial>
    <spatial name="FDP_ring"><site site="FDP_ring_o"/><site site="FDP_ring_0a"/><site site="FDP_ring_0b"/><site site="FDP_ring_1a"/><site site="FDP_ring_1b"/><site site="FDP_ring_2a"/><site site="FDP_ring_2b"/><site site="FDP_ring_3a"/><site site="FDP_ring_3b"/><site site="FDP_ring_i"/></spatial>
    <spatial name="FDS_ring"><site site="FDS_ring_o"/><site site="FDS_ring_0a"/><site site="FDS_ring_0b"/><site site="FDS_ring_1a"/><site site="FDS_ring_1b"/><site site="FDS_ring_2a"/><site site="FDS_ring_2b"/><site site="FDS_ring_i"/></spatial>
    <spatial name="EDC_ring"><site site="EDC_ring_o"/><site site="EDC_ring_0a"/><site site="EDC_ring_0b"/><site site="EDC_ring_1a"/><site site="EDC_ring_1b"/><site site="EDC_ring_2a"/><site site="EDC_ring_2b"/><site site="EDC_ring_3a"/><site site="EDC_ring_3b"/><site site="EDC_ring_i"/></spatial>
    <spatial name="LUM_ring"><site site="LUM_ring_o"/><site site="LUM_ring_0a"/><site site="LUM_ring_0b"/><site site="LUM_ring_1a"/><site site="LUM_ring_1b"/><site site="LUM_ring_2a"/><site site="LUM_ring_2b"/><site site="LUM_ring_i"/></spatial>
    <spatial name="DI_ring"><site site="DI_ring_o"/><site site="DI_ring_0a"/><site site="DI_ring_0b"/><site site="DI_ring_i"/></spatial>
    <spatial name="PI_ring"><site site="PI_ring_o"/><site site="PI_ring_0a"/><site site="PI_ring_0b"/><site site="PI_ring_i"/></spatial>
    <spatial name="FDP_little"><site site="FDP_little_o"/><site site="FDP_little_0a"/><site site="FDP_little_0b"/><site site="FDP_little_1a"/><site site="FDP_little_1b"/><site site="FDP_little_2a"/><site site="FDP_little_2b"/><site site="FDP_little_3a"/><site site="FDP_little_3b"/><site site="FDP_little_i"/></spatial>
    <spatial name="FDS_little"><site site="FDS_little_o"/><site site="FDS_little_0a"/><site site="FDS_little_0b"/><site site="FDS_little_1a"/><site site="FDS_little_1b"/><site site="FDS_little_2a"/><site site="FDS_little_2b"/><site site="FDS_little_i"/></spatial>
    <spatial name="EDC_little"><site site="EDC_little_o"/><site site="EDC_little_0a"/><site site="EDC_little_0b"/><site site="EDC_little_1a"/><site site="EDC_little_1b"/><site site="EDC_little_2a"/><site site="EDC_little_2b"/><site site="EDC_little_3a"/><site site="EDC_little_3b"/><site site="EDC_little_i"/></spatial>
    <spatial name="LUM_little"><site site="LUM_little_o"/><site site="LUM_little_0a"/><site site="LUM_little_0b"/><site site="LUM_little_1a"/><site site="LUM_little_1b"/><site site="LUM_little_2a"/><site site="LUM_little_2b"/><site site="LUM_little_i"/></spatial>
    <spatial name="DI_little"><site site="DI_little_o"/><site site="DI_little_0a"/><site site="DI_little_0b"/><site site="DI_little_i"/></spatial>
    <spatial name="PI_little"><site site="PI_little_o"/><site site="PI_little_0a"/><site site="PI_little_0b"/><site site="PI_little_i"/></spatial>
    <spatial name="FPL"><site site="FPL_o"/><site site="FPL_0a"/><site site="FPL_0b"/><site site="FPL_1a"/><site site="FPL_1b"/><site site="FPL_2a"/><site site="FPL_2b"/><site site="FPL_3a"/><site site="FPL_3b"/><site site="FPL_i"/></spatial>
    <spatial name="EPL"><site site="EPL_o"/><site site="EPL_0a"/><site site="EPL_0b"/><site site="EPL_1a"/><site site="EPL_1b"/><site site="EPL_2a"/><site site="EPL_2b"/><site site="EPL_3a"/><site site="EPL_3b"/><site site="EPL_i"/></spatial>
    <spatial name="EPB"><site site="EPB_o"/><site site="EPB_0a"/><site site="EPB_0b"/><site site="EPB_1a"/><site site="EPB_1b"/><site site="EPB_2a"/><site site="EPB_2b"/><site site="EPB_i"/></spatial>
    <spatial name="APL"><site site="APL_o"/><site site="APL_0a"/><site site="APL_0b"/><site site="APL_1a"/><site site="APL_1b"/><site site="APL_i"/></spatial>
    <spatial name="APB"><site site="APB_o"/><site site="APB_0a"/><site site="APB_0b"/><site site="APB_1a"/><site site="APB_1b"/><site site="APB_i"/></spatial>
    <spatial name="FPB"><site site="FPB_o"/><site site="FPB_0a"/><site site="FPB_0b"/><site site="FPB_1a"/><site site="FPB_1b"/><site site="FPB_i"/></spatial>
    <spatial name="OP"><site site="OP_o"/><site site="OP_0a"/><site site="OP_0b"/><site site="OP_i"/></spatial>
    <spatial name="ADP"><site site="ADP_o"/><site site="ADP_0a"/><site site="ADP_0b"/><site site="ADP_1a"/><site site="ADP_1b"/><site site="ADP_i"/></spatial>
    <spatial name="FCR"><site site="FCR_o"/><site site="FCR_0a"/><site site="FCR_0b"/><site site="FCR_i"/></spatial>
    <spatial name="FCU"><site site="FCU_o"/><site site="FCU_0a"/><site site="FCU_0b"/><site site="FCU_i"/></spatial>
    <spatial name="ECRL"><site site="ECRL_o"/><site site="ECRL_0a"/><site site="ECRL_0b"/><site site="ECRL_i"/></spatial>
    <spatial name="ECRB"><site site="ECRB_o"/><site site="ECRB_0a"/><site site="ECRB_0b"/><site site="ECRB_i"/></spatial>
    <spatial name="ECU"><site site="ECU_o"/><site site="ECU_0a"/><site site="ECU_0b"/><site site="ECU_i"/></spatial>
    <spatial name="EIP"><site site="EIP_o"/><site site="EIP_0a"/><site site="EIP_0b"/><site site="EIP_1a"/><site site="EIP_1b"/><site site="EIP_2a"/><site site="EIP_2b"/><site site="EIP_3a"/><site site="EIP_3b"/><site site="EIP_i"/></spatial>
    <spatial name="EDM"><site site="EDM_o"/><site site="EDM_0a"/><site site="EDM_0b"/><site site="EDM_1a"/><site site="EDM_1b"/><site site="EDM_2a"/><site site="EDM_2b"/><site site="EDM_3a"/><site site="EDM_3b"/><site site="EDM_i"/></spatial>
  </tendon>
  <actuator>
    <muscle name="FDP_index" tendon="FDP_index" lengthrange="0.201484 0.231204"/>
    <muscle name="FDS_index" tendon="FDS_index" lengthrange="0.185333 0.212638"/>
    <muscle name="EDC_index" tendon="EDC_index" lengthrange="0.218 0.240494"/>
    <muscle name="LUM_index" tendon="LUM_index" lengthrange="0.126623 0.136647"/>
    <muscle name="DI_index" tendon="DI_index" lengthrange="0.0743486 0.0816422"/>
    <muscle name="PI_index" tendon="PI_index" lengthrange="0.0743503 0.0817048"/>
    <muscle name="FDP_middle" tendon="FDP_middle" lengthrange="0.20875 0.237334"/>
    <muscle name="FDS_middle" tendon="FDS_middle" lengthrange="0.190042 0.21653"/>
    <muscle name="EDC_middle" tendon="EDC_middle" lengthrange="0.225294 0.246123"/>
    <muscle name="LUM_middle" tendon="LUM_middle" lengthrange="0.135668 0.14571"/>
    <muscle name="DI_middle" tendon="DI_middle" lengthrange="0.0773476 0.0847122"/>
    <muscle name="PI_middle" tendon="PI_middle" lengthrange="0.0773665 0.0846956"/>
    <muscle name="FDP_ring" tendon="FDP_ring" lengthrange="0.203277 0.231879"/>
    <muscle name="FDS_ring" tendon="FDS_ring" lengthrange="0.185312 0.21251"/>
    <muscle name="EDC_ring" tendon="EDC_ring" lengthrange="0.219571 0.241651"/>
    <muscle name="LUM_ring" tendon="LUM_ring" lengthrange="0.129874 0.140027"/>
    <muscle name="DI_ring" tendon="DI_ring" lengthrange="0.0755469 0.0828568"/>
    <muscle name="PI_ring" tendon="PI_ring" lengthrange="0.0755473 0.0829252"/>
    <muscle name="FDP_little" tendon="FDP_little" lengthrange="0.187949 0.220802"/>
    <muscle name="FDS_little" tendon="FDS_little" lengthrange="0.174986 0.203825"/>
    <muscle name="EDC_little" tendon="EDC_little" lengthrange="0.205263 0.229028"/>
    <muscle name="LUM_little" tendon="LUM_little" lengthrange="0.112838 0.123505"/>
    <muscle name="DI_little" tendon="DI_little" lengthrange="0.0701477 0.0774789"/>
    <muscle name="PI_little" tendon="PI_little" lengthrange="0.070146 0.0775325"/>
    <muscle name="FPL" tendon="FPL" lengthrange="0.161608 0.191324"/>
    <muscle name="EPL" tendon="EPL" lengthrange="0.166705 0.193913"/>
    <muscle name="EPB" tendon="EPB" lengthrange="0.141948 0.163773"/>
    <muscle name="APL" tendon="APL" lengthrange="0.108047 0.129148"/>
    <muscle name="APB" tendon="APB" lengthrange="0.0686866 0.0825994"/>
    <muscle name="FPB" tendon="FPB" lengthrange="0.0704701 0.0846953"/>
    <muscle name="OP" tendon="OP" lengthrange="0.0519588 0.0617131"/>
    <muscle name="ADP" tendon="ADP" lengthrange="0.0902566 0.103675"/>
    <muscle name="FCR" tendon="FCR" lengthrange="0.101643 0.120988"/>
    <muscle name="FCU" tendon="FCU" lengthrange="0.101427 0.128989"/>
    <muscle name="ECRL" tendon="ECRL" lengthrange="0.101584 0.125061"/>
    <muscle name="ECRB" tendon="ECRB" lengthrange="0.101666 0.120607"/>
    <muscle name="ECU" tendon="ECU" lengthrange="0.101482 0.128161"/>
    <muscle name="EIP" tendon="EIP" lengthrange="0.21761 0.24309"/>
    <muscle name="EDM" tendon="EDM" lengthrange="0.204503 0.232251"/>
  </actuator>
</mujoco>
