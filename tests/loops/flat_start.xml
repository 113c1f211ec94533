<!-- y = y + 8 - y^3: the slope of the residual 8 - y^3 is 0 at the start, so the first Newton
     step is huge (capped) and the line search must pull it back; the root is 2. -->
<diagram schema="1" name="flat_start">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="f" type="Fcn"><param name="expr" value="u + 8 - u^3"/></block>
  <connect from="f.y" to="f.u"/>
  <log signal="f.y" name="y"/>
</diagram>
