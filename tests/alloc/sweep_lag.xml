<!-- sweep_lag.json in XML: the subsystem file of sweep.json. -->
<diagram schema="1" name="sweep_lag">
  <parameters>
    <param name="K" value="1"/>
    <param name="tau" value="1"/>
  </parameters>
  <inport name="u"/>
  <outport name="y"/>
  <block name="tf" type="TransferFcn">
    <param name="num" value="K"/>
    <param name="den" value="[tau 1]"/>
  </block>
  <connect from="u" to="tf.u"/>
  <connect from="tf.y" to="y"/>
</diagram>
