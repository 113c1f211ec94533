<diagram schema="1" name="x">
  <simulation loop_rtol="0"/>
  <block name="a" type="Constant"/>
</diagram>
