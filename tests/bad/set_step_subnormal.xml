<diagram schema="1" name="x">
  <simulation solver="euler" step="1e-310"/>
  <block name="a" type="Constant"/>
</diagram>
