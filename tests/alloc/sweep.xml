<!-- The allocation-failure sweep's diagram (tests/test_alloc_fail.c): small, so that refusing
     each of its allocations in turn stays quick, but with every kind of thing the engine
     allocates for: parameters and an override, an inline subsystem, a subsystem file (a JSON one,
     so both readers run), a Fcn expression inside an algebraic loop, a transport delay and a
     feedback loop. sweep.json is its twin. -->
<diagram schema="1" name="alloc_sweep">
  <parameters>
    <param name="K" value="2"/>
    <param name="tau" value="0.5"/>
  </parameters>
  <simulation stop_time="0.04" solver="rk4" step="1e-3" output_step="0.005"/>
  <block name="ref" type="Step"><param name="time" value="0.005"/></block>
  <block name="err" type="Sum"><param name="signs" value="+-"/></block>
  <subsystem name="ctrl">
    <inport name="e"/>
    <outport name="u"/>
    <block name="gain" type="Gain"><param name="K" value="K"/></block>
    <block name="sum" type="Sum"><param name="signs" value="+-"/></block>
    <block name="cube" type="Fcn"><param name="expr" value="0.5*u^3"/></block>
    <connect from="e" to="gain.u"/>
    <connect from="gain.y" to="sum.u1"/>
    <connect from="sum.y" to="cube.u u"/>
    <connect from="cube.y" to="sum.u2"/>
  </subsystem>
  <block name="dead" type="TransportDelay"><param name="delay" value="0.01"/></block>
  <subsystem name="plant" src="sweep_lag.json">
    <param name="tau" value="tau"/>
  </subsystem>
  <connect from="ref.y" to="err.u1"/>
  <connect from="err.y" to="ctrl.e"/>
  <connect from="ctrl.u" to="dead.u"/>
  <connect from="dead.y" to="plant.u"/>
  <connect from="plant.y" to="err.u2"/>
  <log signal="plant.y" name="y"/>
  <log signal="ctrl.u" name="u"/>
</diagram>
