<diagram schema="1" name="x">
  <subsystem name="s">
    <parameters><param name="gain" value="1"/><param name="offset" value="0"/></parameters>
    <param name="gian" value="3"/>
    <block name="c" type="Constant"><param name="value" value="gain + offset"/></block>
  </subsystem>
</diagram>
