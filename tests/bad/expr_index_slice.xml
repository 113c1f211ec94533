<!-- A slice one past the end: an error naming the index and the size, never a clamp. -->
<diagram schema="1" name="expr_index_slice">
  <parameters><param name="EI" value="linspace(2e6, 1e6, 5)"/></parameters>
  <block name="c" type="Constant"><param name="value" value="EI(2:end+1)"/></block>
</diagram>
