<!-- Two unknowns whose Jacobian is singular at the start 0: y1^3 + y2^3 = 9, y1 - y2 = 1,
     written as y = y + F(y) in two Fcns and a Mux. The only real solution is (2, 1):
     y2 = y1 - 1 makes y1^3 + (y1 - 1)^3 strictly increasing. -->
<diagram schema="1" name="vector_flat">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="m" type="Mux"><param name="inputs" value="2"/></block>
  <block name="f1" type="Fcn"><param name="expr" value="u(1) + 9 - u(1)^3 - u(2)^3"/></block>
  <block name="f2" type="Fcn"><param name="expr" value="u(2) + u(1) - u(2) - 1"/></block>
  <connect from="f1.y" to="m.u1"/>
  <connect from="f2.y" to="m.u2"/>
  <connect from="m.y" to="f1.u f2.u"/>
  <log signal="f1.y" name="y1"/>
  <log signal="f2.y" name="y2"/>
</diagram>
