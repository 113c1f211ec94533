<diagram schema="1" name="x">
  <block name="a" type="Constant"/>
  <subsystem name="air">
    <inport name="delta"/> <outport name="theta"/> <outport name="q"/>
    <block name="g" type="Gain"/> <block name="h" type="Gain"/>
    <connect from="delta" to="g.u h.u"/>
    <connect from="g.y" to="theta"/> <connect from="h.y" to="q"/>
  </subsystem>
  <connect from="a.y" to="air.delta"/>
  <log signal="air" name="air"/>
</diagram>
