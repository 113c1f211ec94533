<!-- A launch vehicle's pitch axis through max-q (illustrative numbers; the worked example of
     docs/lti.md, "Worked example: tuning through max-q"). The plant is frozen-coefficient
     linear in time, the actuator and the wind are not:
       rigid body  theta'' = a(t) theta + b(t) (delta + delta_w): a(t) the static instability
                   (the paper's A6), peaking at max-q (t = 60 s), b(t) the control
                   effectiveness; the wind's moment enters as an equivalent gimbal angle delta_w;
       bending     the first mode w_b(t) (rising from 14 to 19 rad/s as propellant burns),
                   zeta 0.01, excited by the gimbal and seen by the attitude sensor;
       actuator    second order, 30 rad/s, zeta 0.7, limits +-0.15 rad and 0.6 rad/s;
       computer    a 20 ms delay;
       regulator   a PD gain-scheduled on time for a rigid closed loop of frequency w_c and
                   damping zeta_c at every breakpoint, P = (w_c^2 + a)/b, D = 2 zeta_c w_c / b,
                   on the attitude error through the bending notch at w_notch;
       wind        a 1-cosine gust centred at max-q plus band-limited turbulence.
     w_c, zeta_c and w_notch are the design parameters limber tune adjusts. -->
<diagram schema="1" name="launch_maxq">
  <parameters>
    <param name="bp" value="[0 20 40 50 60 70 80 100 120]"/>
    <param name="a_bp" value="[0.3 0.8 1.6 2.2 2.6 2.3 1.7 0.8 0.3]"/>
    <param name="b_bp" value="[1.8 2.0 2.4 2.7 3.0 3.1 3.2 3.4 3.6]"/>
    <param name="wb_bp" value="[14 14.5 15 15.5 16 16.5 17 18 19]"/>
    <param name="zeta_b" value="0.01"/>
    <param name="g_b" value="0.004"/>
    <param name="w_c" value="1.2"/>
    <param name="zeta_c" value="0.5"/>
    <param name="w_notch" value="20"/>
    <param name="delay" value="0.02"/>
    <param name="theta_cmd" value="0.02"/>
    <param name="gust" value="0.01"/>
    <param name="turbulence" value="1e-6"/>
  </parameters>
  <simulation stop_time="120" solver="rk4" step="0.01" output_step="0.1"/>

  <block name="cmd" type="Step"><param name="time" value="10"/><param name="after" value="theta_cmd"/></block>
  <block name="err" type="Sum"><param name="signs" value="+-"/></block>
  <block name="pd" type="ScheduledPID">
    <param name="breakpoints" value="bp"/>
    <param name="P" value="(w_c^2 + a_bp) ./ b_bp"/>
    <param name="I" value="0"/>
    <param name="D" value="2*zeta_c*w_c ./ b_bp"/>
    <param name="N" value="40"/>
  </block>
  <block name="computer" type="TransportDelay"><param name="delay" value="delay"/></block>
  <block name="actuator" type="Actuator">
    <param name="wn" value="30"/><param name="zeta" value="0.7"/>
    <param name="lower" value="-0.15"/><param name="upper" value="0.15"/>
    <param name="rate_limit" value="0.6"/>
  </block>

  <!-- the wind as an equivalent gimbal angle: a 1-cosine gust over 50..70 s, and turbulence -->
  <block name="clock" type="Clock"/>
  <block name="gust_shape" type="Fcn">
    <param name="expr" value="gust*(u > 50 &amp; u &lt; 70)*(1 - cos(2*pi*(u - 50)/20))/2"/>
  </block>
  <block name="noise" type="BandLimitedWhiteNoise">
    <param name="intensity" value="turbulence"/><param name="sample_time" value="0.01"/>
  </block>
  <block name="turb" type="TransferFcn"><param name="num" value="1"/><param name="den" value="[0.5 1]"/></block>
  <block name="wind" type="Sum"><param name="signs" value="++"/></block>
  <block name="moment" type="Sum"><param name="signs" value="++"/></block>

  <block name="body" type="ScheduledTransferFcn">
    <param name="breakpoints" value="bp"/>
    <param name="num" value="b_bp'"/>
    <param name="den" value="[ones(9, 1), zeros(9, 1), -a_bp']"/>
  </block>
  <block name="bending" type="ScheduledTransferFcn">
    <param name="breakpoints" value="bp"/>
    <param name="num" value="g_b*(wb_bp.^2)'"/>
    <param name="den" value="[ones(9, 1), 2*zeta_b*wb_bp', (wb_bp.^2)']"/>
  </block>
  <block name="sensor" type="Sum"><param name="signs" value="++"/></block>
  <block name="notch" type="Notch">
    <param name="w" value="w_notch"/><param name="zeta_z" value="0.02"/><param name="zeta_p" value="0.5"/>
  </block>

  <connect from="cmd.y" to="err.u1"/>
  <connect from="notch.y" to="err.u2"/>
  <connect from="err.y" to="pd.u"/>
  <connect from="pd.y" to="computer.u"/>
  <connect from="computer.y" to="actuator.u"/>
  <connect from="clock.y" to="gust_shape.u"/>
  <connect from="gust_shape.y" to="wind.u1"/>
  <connect from="noise.y" to="turb.u"/>
  <connect from="turb.y" to="wind.u2"/>
  <connect from="actuator.delta" to="moment.u1 bending.u"/>
  <connect from="wind.y" to="moment.u2"/>
  <connect from="moment.y" to="body.u"/>
  <connect from="body.y" to="sensor.u1"/>
  <connect from="bending.y" to="sensor.u2"/>
  <connect from="sensor.y" to="notch.u"/>

  <log signal="body.y" name="theta" unit="rad"/>
  <log signal="actuator.delta" name="delta" unit="rad"/>
  <log signal="bending.y" name="bending" unit="rad"/>
  <log signal="wind.y" name="delta_w" unit="rad"/>
</diagram>
