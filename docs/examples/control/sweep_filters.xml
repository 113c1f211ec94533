<!-- A chirp through the bending notch and through a filtered PID: tests/ref_control.py compares
     the sweeps with scipy.signal.chirp, and both outputs with the transfer functions realized
     by scipy.signal.tf2ss, driven by scipy's sweep and integrated by solve_ivp. -->
<diagram schema="1" name="sweep_filters">
  <simulation stop_time="20" solver="dopri5" rtol="1e-10" atol="1e-12" output_step="0.005"/>
  <block name="sweep" type="Chirp">
    <param name="f0" value="0.1"/>
    <param name="f1" value="6"/>
    <param name="T" value="20"/>
  </block>
  <block name="logsweep" type="Chirp">
    <param name="f0" value="0.1"/>
    <param name="f1" value="6"/>
    <param name="T" value="20"/>
    <param name="sweep" value="log"/>
  </block>
  <block name="notch" type="Notch">
    <param name="w" value="15"/>
    <param name="zeta_z" value="0.05"/>
    <param name="zeta_p" value="0.5"/>
  </block>
  <block name="pid" type="PID">
    <param name="P" value="2"/>
    <param name="I" value="1.5"/>
    <param name="D" value="0.3"/>
    <param name="N" value="40"/>
  </block>
  <connect from="sweep.y" to="notch.u"/>
  <connect from="logsweep.y" to="pid.u"/>
  <log signal="sweep.y" name="sweep"/>
  <log signal="logsweep.y" name="logsweep"/>
  <log signal="notch.y" name="notch"/>
  <log signal="pid.y" name="pid"/>
</diagram>
