<diagram schema="1" name="x">
  <simulation start_time="20"/>
  <block name="a" type="Constant"/>
</diagram>
