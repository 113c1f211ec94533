<diagram schema="1" name="x">
  <block name="a" type="Constant"/>
  <subsystem name="ctl" src="src_open_inport_lib.xml"/>
  <block name="k" type="Gain"/>
  <connect from="ctl.y" to="k.u"/>
</diagram>
