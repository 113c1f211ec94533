<!-- The same unstable pitch axis as pitch_plant.xml, closed by the regulator that
     tests/cli_design.sh writes next to it as reg.xml (limber lti lqg, then reduce with the block option): the
     measurement plant.y goes in, the command reg.u out, through the saturation (the nonlinear
     part). It starts at theta = 0.1 rad and a disturbance torque steps in at t = 2. -->
<diagram schema="1" name="pitch_lqg">
  <parameters>
    <param name="a" value="2"/>
    <param name="b" value="3"/>
    <param name="tau" value="0.05"/>
    <param name="limit" value="0.5"/>
  </parameters>
  <simulation stop_time="20" solver="rk4" step="1e-3" output_step="0.01"/>
  <subsystem name="reg" src="reg.xml"/>
  <block name="sat" type="Saturation">
    <param name="lower" value="-limit"/><param name="upper" value="limit"/>
  </block>
  <block name="act" type="TransferFcn"><param name="num" value="1"/><param name="den" value="[tau 1]"/></block>
  <block name="dist" type="Step"><param name="time" value="2"/><param name="after" value="0.1"/></block>
  <block name="torque" type="Sum"><param name="signs" value="++"/></block>
  <block name="plant" type="StateSpace">
    <param name="A" value="[0 1; a 0]"/><param name="B" value="[0; b]"/>
    <param name="C" value="[1 0]"/><param name="D" value="0"/><param name="x0" value="[0.1 0]"/>
  </block>
  <connect from="reg.u" to="sat.u"/>
  <connect from="sat.y" to="act.u"/>
  <connect from="act.y" to="torque.u1"/>
  <connect from="dist.y" to="torque.u2"/>
  <connect from="torque.y" to="plant.u"/>
  <connect from="plant.y" to="reg.y"/>
  <log signal="plant.y" name="theta"/>
  <log signal="reg.u" name="u"/>
</diagram>
