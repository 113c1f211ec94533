<!-- A finite run far from t = 0: no step an adaptive solver may take moves time there, so the
     settings are refused (exit 2) instead of failing in ARKODE (exit 1). -->
<diagram schema="1" name="limit_time_magnitude">
  <simulation start_time="-1e308" stop_time="1e307"/>
  <block name="c" type="Constant"/>
  <block name="i" type="Integrator"/>
  <connect from="c.y" to="i.u"/>
</diagram>
