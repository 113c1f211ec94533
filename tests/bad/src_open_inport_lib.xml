<diagram schema="1" name="ctl">
  <inport name="u"/>
  <outport name="y"/>
  <block name="k" type="Gain"><param name="K" value="2"/></block>
  <connect from="u" to="k.u"/>
  <connect from="k.y" to="y"/>
</diagram>
