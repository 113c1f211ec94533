<diagram schema="1" name="x">
  <block name="cmd" type="Step"/>
  <block name="act" type="Actuator"/>
  <connect from="cmd.y" to="act.u"/>
  <log signal="act.delta_dt"/>
</diagram>
