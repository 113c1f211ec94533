<diagram schema="1" name="x">
  <simulation max_step="-1"/>
  <block name="a" type="Constant"/>
</diagram>
