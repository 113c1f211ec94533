<!-- 2048^3 = 8.6e9 operations for one parameter (72 s before the budget). -->
<diagram schema="1" name="limit_expr_matmul">
  <parameters><param name="A" value="ones(2048)*ones(2048)"/></parameters>
  <block name="c" type="Constant"/>
</diagram>
