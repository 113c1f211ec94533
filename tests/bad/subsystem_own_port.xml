<diagram schema="1" name="x">
  <block name="a" type="Constant"/>
  <subsystem name="air">
    <inport name="delta"/> <outport name="theta"/>
    <block name="g" type="Gain"/>
    <connect from="detla" to="g.u"/> <connect from="g.y" to="theta"/>
  </subsystem>
  <connect from="a.y" to="air.delta"/>
</diagram>
