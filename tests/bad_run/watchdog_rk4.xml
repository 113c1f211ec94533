<!-- x' = -1000 x with rk4 at h = 0.01: each step multiplies x by about 291 (x is 8e73 at t = 0.3
     and the run would exit 0); the growth watchdog max_abs stops it, naming what grew. -->
<diagram schema="1" name="watchdog_rk4">
  <simulation stop_time="0.3" solver="rk4" step="0.01" max_abs="1e6"/>
  <block name="x" type="Integrator"><param name="x0" value="1"/></block>
  <block name="k" type="Gain"><param name="K" value="-1000"/></block>
  <connect from="x.y" to="k.u"/>
  <connect from="k.y" to="x.u"/>
  <log signal="x.y"/>
</diagram>
