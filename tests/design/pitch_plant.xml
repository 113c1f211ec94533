<!-- The plant of tests/cli_design.sh: an aerodynamically unstable rigid pitch axis
     theta'' = a theta + b delta (poles +-sqrt(a)) behind a saturated first-order actuator, driven
     by a constant command, for limber linearize with input cmd.y and output plant.y. -->
<diagram schema="1" name="pitch_plant">
  <parameters>
    <param name="a" value="2"/>
    <param name="b" value="3"/>
    <param name="tau" value="0.05"/>
    <param name="limit" value="0.5"/>
  </parameters>
  <simulation stop_time="1" solver="rk4" step="1e-3" output_step="0.01"/>
  <!-- A Step that never steps rather than a Constant: a constant signal is frozen by the
       linearizer, and so would be the saturation it feeds. -->
  <block name="cmd" type="Step"><param name="time" value="1e6"/><param name="after" value="0"/></block>
  <block name="sat" type="Saturation">
    <param name="lower" value="-limit"/><param name="upper" value="limit"/>
  </block>
  <block name="act" type="TransferFcn"><param name="num" value="1"/><param name="den" value="[tau 1]"/></block>
  <block name="plant" type="StateSpace">
    <param name="A" value="[0 1; a 0]"/><param name="B" value="[0; b]"/>
    <param name="C" value="[1 0]"/><param name="D" value="0"/>
  </block>
  <connect from="cmd.y" to="sat.u"/>
  <connect from="sat.y" to="act.u"/>
  <connect from="act.y" to="plant.u"/>
  <log signal="plant.y" name="theta"/>
</diagram>
