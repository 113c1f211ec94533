<!-- A Pulse whose on-time is not shorter than its period. -->
<diagram schema="1" name="pulse_width">
  <block name="p" type="Pulse"><param name="period" value="0.5"/><param name="width" value="0.5"/></block>
  <block name="x" type="Integrator"/>
  <connect from="p.y" to="x.u"/>
</diagram>
