<!-- A Fcn block's constant part, folded when the diagram compiles (so `check` refuses it too):
     2048^3 = 8.6e9 operations (minutes per run before its compile was held to expr_flops). -->
<diagram schema="1" name="limit_expr_fcn">
  <block name="s" type="Sine"/>
  <block name="f" type="Fcn"><param name="expr" value="u + max(max(ones(2048)*ones(2048)))"/></block>
  <connect from="s.y" to="f.u"/>
</diagram>
