<!-- eye(2048)^1e300: about 2000 products of 2048 x 2048 matrices (hours before the budget). -->
<diagram schema="1" name="limit_expr_mpower">
  <block name="c" type="Constant"><param name="value" value="eye(2048)^1e300"/></block>
</diagram>
