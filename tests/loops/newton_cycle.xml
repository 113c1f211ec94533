<!-- y = 3 y - y^3 - 2, that is z^3 - 2 z + 2 = 0: Newton from 0 cycles 0, 1, 0, 1, ...; the
     line search stops at the local minimum of |F| near 0.816, which is no root, and the
     bracketing fallback finds the one real root, near -1.769. -->
<diagram schema="1" name="newton_cycle">
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="f" type="Fcn"><param name="expr" value="3 * u - u^3 - 2"/></block>
  <connect from="f.y" to="f.u"/>
  <log signal="f.y" name="y"/>
</diagram>
