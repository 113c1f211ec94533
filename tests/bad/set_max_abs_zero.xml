<diagram schema="1" name="set_max_abs_zero">
  <simulation stop_time="1" max_abs="0"/>
  <block name="c" type="Constant"/>
</diagram>
