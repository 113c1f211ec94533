<diagram schema="1" name="x">
  <simulation solver="rk4" step="0"/>
  <block name="a" type="Constant"/>
</diagram>
