<!-- Two unknowns with no real solution from t = 0.5 on: y1 = y1 + s (y1^2 + y2^2 + 1), whose
     residual is at least 1 once the step s is 1, and y2 = y1 + y2. Levenberg-Marquardt finds
     the minimum of the residual, at y1 = 0, and reports it; the rows before t = 0.5 stay. -->
<diagram schema="1" name="x">
  <simulation stop_time="1" solver="rk4" step="0.1"/>
  <block name="st" type="Step"><param name="time" value="0.5"/></block>
  <block name="m" type="Mux"><param name="inputs" value="2"/></block>
  <block name="f1" type="Fcn">
    <param name="inputs" value="2"/>
    <param name="expr" value="u1(1) + u2 * (u1(1)^2 + u1(2)^2 + 1)"/>
  </block>
  <block name="f2" type="Fcn"><param name="expr" value="u(1) + u(2)"/></block>
  <connect from="f1.y" to="m.u1"/>
  <connect from="f2.y" to="m.u2"/>
  <connect from="m.y" to="f1.u1 f2.u"/>
  <connect from="st.y" to="f1.u2"/>
  <log signal="f1.y"/>
</diagram>
