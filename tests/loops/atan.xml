<!-- y = y + atan(5 (2 - y)): the root is 2, but Newton from 0 overshoots ever further (atan
     flattens out); the line search keeps each step inside what lowers the residual. -->
<diagram schema="1" name="atan">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="f" type="Fcn"><param name="expr" value="u + atan(5 * (2 - u))"/></block>
  <connect from="f.y" to="f.u"/>
  <log signal="f.y" name="y"/>
</diagram>
