<!-- The allocation-failure sweep's block diagram (tests/test_alloc_fail.c, test_flex_sweep): a
     free-free FlexBeam (uniform, 8 stations, EI given) with a point load and sensor stations,
     so its init allocates through the host (lb_host.alloc) for the compliance, the inertia
     relief, the modes and both spline interpolations; a Fcn with two inputs allocates its
     variable names the same way. Kept small: the sweep loads, compiles and runs it once per
     allocation. -->
<diagram schema="1" name="alloc_flex">
  <simulation stop_time="0.01" solver="rk4" step="1e-3" output_step="0.005"/>
  <block name="push" type="Step"><param name="time" value="0.002"/></block>
  <block name="shape" type="Fcn"><param name="expr" value="u1 - 0.5*u2(2)"/><param name="inputs" value="2"/></block>
  <block name="loads" type="Mux"><param name="inputs" value="2"/></block>
  <block name="zero" type="Constant"><param name="value" value="zeros(1,8)"/></block>
  <block name="beam" type="FlexBeam">
    <param name="stations" value="[0 1 2 3 4 5 6 7]/7"/>
    <param name="mass_per_length" value="ones(1,8)"/>
    <param name="EI" value="ones(1,8)"/>
    <param name="modes" value="3"/>
    <param name="load_stations" value="0.33"/>
    <param name="sensor_stations" value="[0.25 0.5]"/>
  </block>
  <connect from="push.y" to="shape.u1"/>
  <connect from="beam.w_s" to="shape.u2"/>
  <connect from="zero.y" to="loads.u1"/>
  <connect from="shape.y" to="loads.u2"/>
  <connect from="loads.y" to="beam.f"/>
  <log signal="beam.eta" name="eta"/>
  <log signal="beam.w_s" name="w_s"/>
</diagram>
