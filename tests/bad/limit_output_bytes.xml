<!-- 1e10 rows of time and one value: about 5e11 bytes of CSV, refused before the run. -->
<diagram schema="1" name="limit_output_bytes">
  <simulation stop_time="1e7" solver="rk4" step="1e-3"/>
  <block name="c" type="Constant"/>
  <log signal="c.y"/>
</diagram>
