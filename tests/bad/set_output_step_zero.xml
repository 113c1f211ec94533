<diagram schema="1" name="x">
  <simulation output_step="0"/>
  <block name="a" type="Constant"/>
</diagram>
