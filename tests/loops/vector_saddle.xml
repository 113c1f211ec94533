<!-- y1^2 + y2^2 = 4 and y2 = 1 - exp(y1), from 0: there the Jacobian is singular and the
     gradient of the residual vanishes too (a saddle of |F|^2, not a minimum). Newton cannot
     start; Levenberg-Marquardt probes along the axes, leaves the saddle and finds one of the
     two solutions, (-1.8163, 0.8374) or (1.0042, -1.7296). -->
<diagram schema="1" name="vector_saddle">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="m" type="Mux"><param name="inputs" value="2"/></block>
  <block name="f1" type="Fcn"><param name="expr" value="u(1) + 4 - u(1)^2 - u(2)^2"/></block>
  <block name="f2" type="Fcn"><param name="expr" value="1 - exp(u(1))"/></block>
  <connect from="f1.y" to="m.u1"/>
  <connect from="f2.y" to="m.u2"/>
  <connect from="m.y" to="f1.u f2.u"/>
  <log signal="f1.y" name="y1"/>
  <log signal="f2.y" name="y2"/>
</diagram>
