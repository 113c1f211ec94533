<diagram schema="1" name="x">
  <simulation start_time="-1e308" stop_time="1e308"/>
  <block name="a" type="Constant"/>
</diagram>
