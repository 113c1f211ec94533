<!-- y = 1 - y^3: one Fcn fed back to itself, solved from 0 (issue 9). The root is the real
     root of y^3 + y - 1, Cardano's formula in tests/ref_loops.py. -->
<diagram schema="1" name="self_cubic">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="f" type="Fcn"><param name="expr" value="1 - u^3"/></block>
  <connect from="f.y" to="f.u"/>
  <log signal="f.y" name="y"/>
</diagram>
