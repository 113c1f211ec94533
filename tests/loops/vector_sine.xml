<!-- A vector loop driven in time: y1 = sin(t) + 0.5 cos(y2), y2 = 0.3 y1^3 - 0.2 y2 + t/10,
     through a Mux (the tear). Checked against scipy.optimize.fsolve at every row. -->
<diagram schema="1" name="vector_sine">
  <simulation stop_time="5" solver="dopri5" rtol="1e-8" atol="1e-10" output_step="0.25"/>
  <block name="src" type="Sine"/>
  <block name="clk" type="Clock"/>
  <block name="m" type="Mux"><param name="inputs" value="4"/></block>
  <block name="f1" type="Fcn"><param name="expr" value="u(3) + 0.5 * cos(u(2))"/></block>
  <block name="f2" type="Fcn"><param name="expr" value="0.3 * u(1)^3 - 0.2 * u(2) + u(4) / 10"/></block>
  <block name="acc" type="Integrator"/>
  <connect from="f1.y" to="m.u1"/>
  <connect from="f2.y" to="m.u2"/>
  <connect from="src.y" to="m.u3"/>
  <connect from="clk.y" to="m.u4"/>
  <connect from="m.y" to="f1.u f2.u"/>
  <connect from="f1.y" to="acc.u"/>
  <log signal="f1.y" name="y1"/>
  <log signal="f2.y" name="y2"/>
</diagram>
