<diagram schema="1" name="x">
  <block name="cmd" type="Step"/>
  <block name="act" type="Actuator"/>
  <block name="k" type="Gain"/>
  <connect from="cmd.y" to="act.u"/>
  <connect from="act.delta_dto" to="k.u"/>
</diagram>
