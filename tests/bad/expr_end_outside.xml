<!-- 'end' outside an index. -->
<diagram schema="1" name="expr_end_outside">
  <block name="c" type="Constant"><param name="value" value="1:end"/></block>
</diagram>
