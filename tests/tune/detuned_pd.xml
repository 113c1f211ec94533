<!-- limber tune's test loop (tests/cli_tune.sh): the pitch axis of a statically unstable
     vehicle whose instability a(t) and control effectiveness b(t) change along the flight,
     theta'' = a(t) theta + b(t) delta, behind a 30 rad/s actuator with limits and a 20 ms
     delay, under a PD law on the attitude error (derivative filtered at N = 40 rad/s). The
     derivative gain KD is deliberately low: the loop is stable but its phase margin is about
     3 degrees (2.6 to 3.2) at the instants of the test, and the step at t = 5 s rings. expr_gain is there for the test
     that an expression is refused as a start value. -->
<diagram schema="1" name="detuned_pd">
  <parameters>
    <param name="KP" value="1.5"/>
    <param name="KD" value="0.15"/>
    <param name="theta_cmd" value="0.05"/>
    <param name="N_d" value="40"/>
    <param name="expr_gain" value="2*KP"/>
  </parameters>
  <simulation stop_time="100" solver="rk4" step="0.005" output_step="0.05"/>
  <block name="cmd" type="Step"><param name="time" value="5"/><param name="after" value="theta_cmd"/></block>
  <block name="err" type="Sum"><param name="signs" value="+-"/></block>
  <block name="pd" type="PID">
    <param name="P" value="KP"/><param name="I" value="0"/><param name="D" value="KD"/>
    <param name="N" value="N_d"/>
  </block>
  <block name="computer" type="TransportDelay"><param name="delay" value="0.02"/></block>
  <block name="actuator" type="Actuator">
    <param name="wn" value="30"/><param name="zeta" value="0.7"/>
    <param name="lower" value="-0.2"/><param name="upper" value="0.2"/>
    <param name="rate_limit" value="1"/>
  </block>
  <block name="body" type="ScheduledTransferFcn">
    <param name="breakpoints" value="[0 30 60 90 120]"/>
    <param name="num" value="[2; 2.5; 3; 3.3; 3.6]"/>
    <param name="den" value="[1 0 -0.5; 1 0 -1.5; 1 0 -2.5; 1 0 -1.5; 1 0 -0.5]"/>
  </block>
  <connect from="cmd.y" to="err.u1"/>
  <connect from="body.y" to="err.u2"/>
  <connect from="err.y" to="pd.u"/>
  <connect from="pd.y" to="computer.u"/>
  <connect from="computer.y" to="actuator.u"/>
  <connect from="actuator.delta" to="body.u"/>
  <log signal="body.y" name="theta" unit="rad"/>
  <log signal="actuator.delta" name="delta" unit="rad"/>
</diagram>
