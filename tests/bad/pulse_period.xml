<!-- A Pulse with a negative period. -->
<diagram schema="1" name="pulse_period">
  <block name="p" type="Pulse"><param name="period" value="-1"/></block>
  <block name="x" type="Integrator"/>
  <connect from="p.y" to="x.u"/>
</diagram>
