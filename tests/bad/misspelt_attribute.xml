<diagram schema="1" name="x">
  <block name="g" tpye="Gain"/>
</diagram>
