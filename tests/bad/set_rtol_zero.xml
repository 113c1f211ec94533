<diagram schema="1" name="x">
  <simulation rtol="0"/>
  <block name="a" type="Constant"/>
</diagram>
