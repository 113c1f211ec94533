<!-- y = y^2 + 1 has no real solution (y^2 - y + 1 >= 3/4): Newton stalls at the minimum of
     the residual near y = 0.5, bracketing finds no sign change, and the run stops at t = 0
     with the loop, its best point and what to try. -->
<diagram schema="1" name="x">
  <simulation stop_time="1" solver="rk4" step="0.1"/>
  <block name="f" type="Fcn"><param name="expr" value="u^2 + 1"/></block>
  <connect from="f.y" to="f.u"/>
  <log signal="f.y"/>
</diagram>
