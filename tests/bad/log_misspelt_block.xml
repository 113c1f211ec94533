<diagram schema="1" name="x">
  <block name="cmd" type="Step"/>
  <block name="plant" type="TransferFcn"/>
  <connect from="cmd.y" to="plant.u"/>
  <log signal="plnt.y"/>
</diagram>
