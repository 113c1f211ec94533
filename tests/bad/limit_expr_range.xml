<!-- A station list of 1e12 elements: refused by the budget before anything is allocated. -->
<diagram schema="1" name="limit_expr_range">
  <parameters><param name="stations" value="0:1e-12:1"/></parameters>
  <block name="c" type="Constant"><param name="value" value="numel(stations)"/></block>
</diagram>
