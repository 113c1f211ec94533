<!-- A discrete anti-windup PI, twice: as a new user built it by hand from UnitDelay,
     Saturation, Sum and Gain, and as one PID block. Both close a loop around their own plant
     1/(s + 1); tests/test_control.c checks that the two loops agree to 1e-12.

     The controller (Ts = 0.05, back-calculation gain Kb):
       v[k] = Kp e[k] + xi[k],   u[k] = sat(v[k]) within [-2, 2],
       xi[k+1] = xi[k] + Ts (Ki e[k] + Kb (u[k] - v[k])).
     The reference asks for 1.8 from t = 0.5 to t = 4: the first error saturates the command. -->
<diagram schema="1" name="antiwindup_pi">
  <parameters>
    <param name="Ts" value="0.05"/>
    <param name="Kp" value="2"/>
    <param name="Ki" value="5"/>
    <param name="Kb" value="4"/>
  </parameters>
  <simulation stop_time="8" solver="dopri5" rtol="1e-10" atol="1e-12" output_step="0.05"/>
  <block name="ref" type="Pulse">
    <param name="amplitude" value="1.8"/>
    <param name="period" value="8"/>
    <param name="width" value="3.5"/>
    <param name="delay" value="0.5"/>
  </block>

  <!-- By hand: ten blocks. -->
  <block name="err_h" type="Sum"><param name="signs" value="+-"/></block>
  <block name="sample_h" type="ZeroOrderHold"><param name="sample_time" value="Ts"/></block>
  <block name="kp_h" type="Gain"><param name="K" value="Kp"/></block>
  <block name="v_h" type="Sum"><param name="signs" value="++"/></block>
  <block name="sat_h" type="Saturation">
    <param name="lower" value="-2"/>
    <param name="upper" value="2"/>
  </block>
  <block name="excess_h" type="Sum"><param name="signs" value="+-"/></block>
  <block name="kb_h" type="Gain"><param name="K" value="Kb*Ts"/></block>
  <block name="ki_h" type="Gain"><param name="K" value="Ki*Ts"/></block>
  <block name="next_h" type="Sum"><param name="signs" value="+++"/></block>
  <block name="xi_h" type="UnitDelay"><param name="sample_time" value="Ts"/></block>
  <block name="plant_h" type="TransferFcn"><param name="den" value="[1 1]"/></block>
  <connect from="ref.y" to="err_h.u1"/>
  <connect from="plant_h.y" to="err_h.u2"/>
  <connect from="err_h.y" to="sample_h.u"/>
  <connect from="sample_h.y" to="kp_h.u"/>
  <connect from="kp_h.y" to="v_h.u1"/>
  <connect from="xi_h.y" to="v_h.u2"/>
  <connect from="v_h.y" to="sat_h.u"/>
  <connect from="sat_h.y" to="excess_h.u1"/>
  <connect from="v_h.y" to="excess_h.u2"/>
  <connect from="excess_h.y" to="kb_h.u"/>
  <connect from="sample_h.y" to="ki_h.u"/>
  <connect from="xi_h.y" to="next_h.u1"/>
  <connect from="ki_h.y" to="next_h.u2"/>
  <connect from="kb_h.y" to="next_h.u3"/>
  <connect from="next_h.y" to="xi_h.u"/>
  <connect from="sat_h.y" to="plant_h.u"/>

  <!-- With the PID block: one block. -->
  <block name="err_p" type="Sum"><param name="signs" value="+-"/></block>
  <block name="pid" type="PID">
    <param name="P" value="Kp"/>
    <param name="I" value="Ki"/>
    <param name="sample_time" value="Ts"/>
    <param name="lower" value="-2"/>
    <param name="upper" value="2"/>
    <param name="anti_windup" value="back-calculation"/>
    <param name="Kb" value="Kb"/>
  </block>
  <block name="plant_p" type="TransferFcn"><param name="den" value="[1 1]"/></block>
  <connect from="ref.y" to="err_p.u1"/>
  <connect from="plant_p.y" to="err_p.u2"/>
  <connect from="err_p.y" to="pid.u"/>
  <connect from="pid.y" to="plant_p.u"/>

  <log signal="sat_h.y" name="u_by_hand"/>
  <log signal="pid.y" name="u_pid"/>
  <log signal="plant_h.y" name="y_by_hand"/>
  <log signal="plant_p.y" name="y_pid"/>
</diagram>
