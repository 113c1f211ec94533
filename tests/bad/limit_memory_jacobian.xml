<!-- 9000 states under bdf-dq: CVODE's dense Newton matrix and its saved copy are
     2 * 9000^2 * 8 = 1.296e9 bytes, past the default memory limit (1 GiB). Refused by check and
     by run before the run, before anything is allocated (docs/limits.md). -->
<diagram schema="1" name="jacobian">
  <simulation stop_time="1" solver="bdf-dq"/>
  <block name="x" type="Integrator"><param name="x0" value="ones(9000,1)"/></block>
  <block name="k" type="Gain"><param name="K" value="-1"/></block>
  <connect from="x.y" to="k.u"/>
  <connect from="k.y" to="x.u"/>
  <log signal="x.y"/>
</diagram>
