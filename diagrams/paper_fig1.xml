<!-- The flexible-vehicles paper, Fig. 1: the control system of a flexible vehicle as a runnable
     diagram. Flight program -> regulator and filters (TransferFcn) -> actuator -> gimballed
     engine -> vehicle (rigid body, elastic line with 2 bending modes, slosh, distributed
     aerodynamics) <- local external actions (the equivalent disturbance W_e of Fig. 2, the shared
     subsystem diagrams/subsystems/disturbance.xml, on DistributedAero's We input) -> sensors
     (integrating gyro and rate gyro at station 12, accelerometer at the tank) -> regulator.
     Built on the test vehicle of diagrams/vehicle_pitch.xml (docs/physics/test-vehicle.md), at
     the same frozen flight condition but starting trimmed (alpha0 = 0): the wind and its
     vortices are the only excitation. Block-by-block mapping, parameters and the numbers a run
     shows: docs/paper-figures.md; checked by tests/test_paper.c. -->
<diagram schema="1" name="paper_fig1">
  <parameters>
    <!-- flight condition -->
    <param name="V0" value="400"/>
    <param name="h0" value="10000"/>
    <param name="alpha0" value="0"/>
    <!-- structure: 11 stations 3 m apart, 3000 kg each, uniform EI -->
    <param name="stations" value="[0 3 6 9 12 15 18 21 24 27 30]"/>
    <param name="m_st" value="3000"/>
    <param name="M0" value="11*m_st"/>
    <param name="x_cg" value="15"/>
    <param name="Iyy" value="m_st*(2*(15^2+12^2+9^2+6^2+3^2))"/>
    <param name="EI" value="2.5e8"/>
    <param name="zeta_bend" value="0.02"/>
    <!-- engine -->
    <param name="T" value="6e5"/>
    <param name="x_gimbal" value="30"/>
    <param name="m_e" value="500"/>
    <param name="l_h" value="0.5"/>
    <param name="J_e" value="100"/>
    <!-- thrust misalignment, rad: the thrust line's angle to the engine axis, in the gimbal
         angle's sense (0: aligned; a dispersed campaign varies it, docs/montecarlo.md) -->
    <param name="eps_T" value="0"/>
    <!-- actuator -->
    <param name="wn_act" value="50"/>
    <param name="zeta_act" value="0.7"/>
    <param name="delta_max" value="0.1"/>
    <param name="rate_max" value="0.6"/>
    <!-- slosh tank: upright cylinder, bottom at station 18 -->
    <param name="R_t" value="1.2"/>
    <param name="h_fill" value="2.4"/>
    <param name="rho_l" value="1100"/>
    <param name="x_tank" value="18"/>
    <param name="zeta_slosh" value="0.02"/>
    <param name="xi1" value="1.841184"/>
    <param name="e2" value="exp(2*xi1*h_fill/R_t)"/>
    <param name="m1" value="rho_l*pi*R_t^2*h_fill*2*((e2-1)/(e2+1))/((h_fill/R_t)*xi1*(xi1^2-1))"/>
    <!-- aerodynamics: normal-force slopes per station (per rad, on S_ref) -->
    <param name="S_ref" value="7"/>
    <param name="cn" value="[0.8 0.3 0.1 0.05 0 0 0 0 0 0.05 0.3]"/>
    <!-- sensor and control law -->
    <param name="x_gyro" value="12"/>
    <param name="KP" value="1.2"/>
    <param name="KD" value="0.6"/>
    <param name="w_f" value="5"/>
    <!-- flight program: a pitch step theta_step at t_step (0: hold the attitude) -->
    <param name="theta_step" value="0.005"/>
    <param name="t_step" value="5"/>
    <!-- local external actions: paper eq. (8), values in docs/paper-figures.md -->
    <param name="sigma_v" value="3"/>
    <param name="T_v" value="0.5"/>
    <param name="W_const" value="5"/>
  </parameters>
  <simulation stop_time="20" solver="rk4" step="1e-3" output_step="0.01"/>

  <!-- rigid body: mass M0 without the slosh mass m1 -->
  <block name="body" type="RigidBodyPitch">
    <param name="mass" value="M0"/><param name="Iyy" value="Iyy"/>
    <param name="u0" value="V0"/><param name="w0" value="V0*tan(alpha0)"/>
  </block>
  <block name="Fx" type="Sum"><param name="signs" value="+++"/></block>
  <!-- the axial equation held at equilibrium (vertical flight: gravity and drag balance the
       thrust), so the flight condition V, qbar stays frozen over the run -->
  <block name="axial_balance" type="Gain"><param name="K" value="-M0/(M0 + m1)"/></block>
  <block name="Fz" type="Sum"><param name="signs" value="+++"/></block>
  <block name="My" type="Sum"><param name="signs" value="+++"/></block>

  <!-- elastic line: loads at the 11 stations (aero), then at the gimbal and the tank -->
  <block name="beam" type="FlexBeam">
    <param name="stations" value="stations"/>
    <param name="masses" value="m_st*ones(1, 11)"/>
    <param name="EI" value="EI*ones(1, 11)"/>
    <param name="modes" value="2"/>
    <param name="modal_damping" value="zeta_bend"/>
    <param name="load_stations" value="[x_gimbal x_tank]"/>
    <param name="sensor_stations" value="[x_gyro x_tank]"/>
  </block>
  <block name="loads" type="Mux"><param name="inputs" value="[11 1 1]"/></block>

  <!-- atmosphere and aerodynamics -->
  <block name="altitude" type="Fcn"><param name="expr" value="h0 - u"/></block>
  <block name="atm" type="Atmosphere"/>
  <block name="qbar" type="DynamicPressure"/>
  <block name="aero" type="DistributedAero">
    <param name="stations" value="stations"/><param name="cn" value="cn"/>
    <param name="S_ref" value="S_ref"/><param name="x_cg" value="x_cg"/>
  </block>
  <!-- local external actions: the equivalent disturbance of Fig. 2 at every station -->
  <subsystem name="gust" src="subsystems/disturbance.xml">
    <param name="sigma_v" value="sigma_v"/>
    <param name="T_v" value="T_v"/>
    <param name="W_const" value="W_const"/>
    <param name="stations" value="stations"/>
  </subsystem>

  <!-- propulsion -->
  <block name="thrust" type="Constant"><param name="value" value="T"/></block>
  <block name="engine" type="GimbaledEngine">
    <param name="x_gimbal" value="x_gimbal"/><param name="x_cg" value="x_cg"/>
    <param name="m_engine" value="m_e"/><param name="l_h" value="l_h"/>
    <param name="J_engine" value="J_e"/>
  </block>
  <!-- the thrust line is the gimbal angle plus the misalignment -->
  <block name="misalignment" type="Constant"><param name="value" value="eps_T"/></block>
  <block name="thrust_line" type="Sum"><param name="signs" value="++"/></block>
  <block name="actuator" type="Actuator">
    <param name="wn" value="wn_act"/><param name="zeta" value="zeta_act"/>
    <param name="lower" value="-delta_max"/><param name="upper" value="delta_max"/>
    <param name="rate_limit" value="rate_max"/>
  </block>

  <!-- slosh: axial acceleration T cos(delta) / (M0 + m1), lateral from an ideal accelerometer
       at the tank station (rigid + elastic) -->
  <block name="fill" type="Constant"><param name="value" value="h_fill"/></block>
  <block name="a_axial" type="Gain"><param name="K" value="1/(M0 + m1)"/></block>
  <block name="a_tank" type="Accelerometer">
    <param name="x_sensor" value="x_tank"/><param name="x_cg" value="x_cg"/>
    <param name="channel" value="2"/>
  </block>
  <block name="slosh" type="Slosh">
    <param name="R" value="R_t"/><param name="x_tank" value="x_tank"/>
    <param name="x_cg" value="x_cg"/><param name="rho_liquid" value="rho_l"/>
    <param name="damping" value="zeta_slosh"/>
  </block>

  <!-- flight program -->
  <block name="program" type="Step">
    <param name="time" value="t_step"/><param name="after" value="theta_step"/>
  </block>
  <!-- sensors: integrating gyro (attitude) and rate gyro at station x_gyro, both seeing the
       elastic rotation there -->
  <block name="att_gyro" type="IntegratingGyro"><param name="channel" value="1"/></block>
  <block name="gyro" type="RateGyro"><param name="channel" value="1"/></block>
  <!-- regulator and filters: delta_c = -(KP (theta_m - theta_prog) + KD q_f),
       q_f = w_f/(s + w_f) q_gyro (the bending filter) -->
  <block name="att_error" type="Sum"><param name="signs" value="+-"/></block>
  <block name="bending_filter" type="TransferFcn">
    <param name="num" value="w_f"/><param name="den" value="[1 w_f]"/>
  </block>
  <block name="kp" type="Gain"><param name="K" value="KP"/></block>
  <block name="kd" type="Gain"><param name="K" value="KD"/></block>
  <block name="law" type="Sum"><param name="signs" value="--"/></block>

  <!-- forces on the rigid body -->
  <connect from="engine.Fx" to="Fx.u1"/>
  <connect from="slosh.Fx" to="Fx.u2"/>
  <connect from="axial_balance.y" to="Fx.u3"/>
  <connect from="engine.Fz" to="Fz.u1"/>
  <connect from="aero.Fz" to="Fz.u2"/>
  <connect from="slosh.Fz" to="Fz.u3"/>
  <connect from="engine.My" to="My.u1"/>
  <connect from="aero.My" to="My.u2"/>
  <connect from="slosh.My" to="My.u3"/>
  <connect from="Fx.y" to="body.Fx"/>
  <connect from="Fz.y" to="body.Fz"/>
  <connect from="My.y" to="body.My"/>

  <!-- loads on the elastic line -->
  <connect from="aero.F" to="loads.u1"/>
  <connect from="engine.load" to="loads.u2"/>
  <connect from="slosh.load" to="loads.u3"/>
  <connect from="loads.y" to="beam.f"/>

  <!-- air data and aerodynamics -->
  <connect from="body.z_e" to="altitude.u"/>
  <connect from="altitude.y" to="atm.h"/>
  <connect from="atm.rho" to="qbar.rho"/>
  <connect from="body.V" to="qbar.V aero.V"/>
  <connect from="qbar.q" to="aero.qbar"/>
  <connect from="body.alpha" to="aero.alpha"/>
  <connect from="body.q" to="aero.q gyro.q"/>
  <connect from="beam.w_dot" to="aero.w_dot"/>
  <connect from="beam.slope" to="aero.slope"/>
  <connect from="body.V" to="gust.V"/>
  <connect from="gust.We" to="aero.We"/>

  <!-- propulsion -->
  <connect from="thrust.y" to="engine.T axial_balance.u"/>
  <connect from="actuator.delta" to="thrust_line.u1"/>
  <connect from="misalignment.y" to="thrust_line.u2"/>
  <connect from="thrust_line.y" to="engine.delta"/>
  <connect from="actuator.delta_ddot" to="engine.delta_ddot"/>

  <!-- slosh -->
  <connect from="fill.y" to="slosh.h"/>
  <connect from="engine.Fx" to="a_axial.u"/>
  <connect from="a_axial.y" to="slosh.a"/>
  <connect from="body.a_z" to="a_tank.a_z"/>
  <connect from="body.q_dot" to="a_tank.q_dot slosh.q_dot"/>
  <connect from="beam.w_ddot_s" to="a_tank.w_ddot"/>
  <connect from="a_tank.y" to="slosh.a_lat"/>

  <!-- control -->
  <connect from="body.theta" to="att_gyro.theta"/>
  <connect from="beam.slope_s" to="att_gyro.slope"/>
  <connect from="beam.slope_rate_s" to="gyro.slope_rate"/>
  <connect from="att_gyro.y" to="att_error.u1"/>
  <connect from="program.y" to="att_error.u2"/>
  <connect from="att_error.y" to="kp.u"/>
  <connect from="gyro.y" to="bending_filter.u"/>
  <connect from="bending_filter.y" to="kd.u"/>
  <connect from="kp.y" to="law.u1"/>
  <connect from="kd.y" to="law.u2"/>
  <connect from="law.y" to="actuator.u"/>

  <log signal="body.theta" name="theta" unit="rad"/>
  <log signal="body.alpha" name="alpha" unit="rad"/>
  <log signal="body.q" name="q" unit="rad/s"/>
  <log signal="actuator.delta" name="delta" unit="rad"/>
  <log signal="gyro.y" name="q_gyro" unit="rad/s"/>
  <log signal="beam.eta" name="eta" unit="kg^0.5 m"/>
  <log signal="slosh.state" name="slosh" unit="rad, rad/s"/>
  <log signal="att_gyro.y" name="theta_gyro" unit="rad"/>
  <log signal="gust.W" name="W" unit="m/s"/>
  <log signal="aero.My" name="My_aero" unit="N m"/>
  <log signal="engine.My" name="My_engine" unit="N m"/>
  <log signal="slosh.My" name="My_slosh" unit="N m"/>
  <log signal="beam.w" name="w" unit="m"/>
  <log signal="beam.w_s" name="w_sensor" unit="m"/>
</diagram>
