<!-- x' = log(1 - t): the derivative is NaN past t = 1, where the adaptive solver's steps stop
     advancing; the failure names the state whose derivative is not finite. -->
<diagram schema="1" name="nonfinite_dopri5">
  <simulation stop_time="2" solver="dopri5"/>
  <block name="x" type="Integrator"><param name="x0" value="1"/></block>
  <block name="f" type="Fcn"><param name="expr" value="log(1 - u)"/></block>
  <block name="c" type="Clock"/>
  <connect from="c.y" to="f.u"/>
  <connect from="f.y" to="x.u"/>
  <log signal="x.y"/>
</diagram>
