<diagram schema="1" name="x">
  <block name="g" type="Gain"><parm name="K" value="2"/></block>
</diagram>
