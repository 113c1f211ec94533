<!-- A gain-scheduled PD pitch loop with a bending notch on an unsteady, statically unstable
     rigid vehicle (illustrative numbers, docs/control-blocks.md):
       plant     theta'' = a(t) theta + b delta: ScheduledTransferFcn b/(s^2 - a(t)) on time,
                 a(t) rising to its max-q value at t = 60 s and falling after;
       sensor    the bending notch (s^2 + 2 zz w s + w^2)/(s^2 + 2 zp w s + w^2) at w = 20 rad/s;
       regulator ScheduledPID on time, P and D from gains.csv (next to this file), N = 50;
       command   a 0.1 rad pitch step at t = 10 s.
     tests/ref_control.py integrates the same equations with scipy and compares theta. -->
<diagram schema="1" name="scheduled_pd_notch">
  <simulation stop_time="120" solver="dopri5" rtol="1e-9" atol="1e-11" output_step="0.5"/>
  <block name="cmd" type="Step">
    <param name="time" value="10"/>
    <param name="after" value="0.1"/>
  </block>
  <block name="err" type="Sum"><param name="signs" value="+-"/></block>
  <block name="pd" type="ScheduledPID">
    <param name="table_file" value="gains.csv"/>
    <param name="N" value="50"/>
  </block>
  <block name="plant" type="ScheduledTransferFcn">
    <param name="breakpoints" value="[0 40 60 80 120]"/>
    <param name="num" value="[2; 2; 2; 2; 2]"/>
    <param name="den" value="[1 0 -0.5; 1 0 -1.5; 1 0 -2.5; 1 0 -1.2; 1 0 -0.3]"/>
  </block>
  <block name="notch" type="Notch">
    <param name="w" value="20"/>
    <param name="zeta_z" value="0.02"/>
    <param name="zeta_p" value="0.5"/>
  </block>
  <connect from="cmd.y" to="err.u1"/>
  <connect from="notch.y" to="err.u2"/>
  <connect from="err.y" to="pd.u"/>
  <connect from="pd.y" to="plant.u"/>
  <connect from="plant.y" to="notch.u"/>
  <log signal="plant.y" name="theta"/>
  <log signal="pd.y" name="delta"/>
</diagram>
