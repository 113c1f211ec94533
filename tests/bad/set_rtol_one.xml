<diagram schema="1" name="x">
  <simulation rtol="1"/>
  <block name="a" type="Constant"/>
</diagram>
