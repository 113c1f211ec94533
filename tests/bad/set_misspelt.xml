<diagram schema="1" name="x">
  <simulation stop_time="1" stoptime="2"/>
  <block name="a" type="Constant"/>
</diagram>
