<!-- A 10 Hz discrete PI controller with a saturated command and a transport delay of three
     sample periods (a dead time) on a first-order plant 1/(3s + 1). The command is held, so the
     delay sees a staircase: it stores both sides of every step and lands on each delayed step
     exactly, and the run matches the exact discrete-time solution of the loop (checked in
     tests/test_discont.c against the zero-order-hold recursion). -->
<diagram schema="1" name="deadtime_pi">
  <parameters>
    <param name="Ts" value="0.1"/>
    <param name="Kp" value="2"/>
    <param name="Ki" value="3"/>
  </parameters>
  <simulation stop_time="10" solver="dopri5" rtol="1e-12" atol="1e-14" output_step="0.1"/>
  <block name="ref" type="Constant"><param name="value" value="0.6"/></block>
  <block name="err" type="Sum"><param name="signs" value="+-"/></block>
  <block name="sample" type="ZeroOrderHold"><param name="sample_time" value="Ts"/></block>
  <!-- Forward-Euler PI: C(z) = Kp + Ki Ts / (z - 1) = (Kp z + Ki Ts - Kp) / (z - 1) -->
  <block name="pi" type="DiscreteTransferFcn">
    <param name="num" value="[Kp, Ki*Ts - Kp]"/>
    <param name="den" value="[1 -1]"/>
    <param name="sample_time" value="Ts"/>
  </block>
  <block name="limit" type="Saturation"/>
  <block name="dead" type="TransportDelay"><param name="delay" value="3*Ts"/></block>
  <block name="plant" type="TransferFcn"><param name="den" value="[3 1]"/></block>
  <connect from="ref.y" to="err.u1"/>
  <connect from="plant.y" to="err.u2"/>
  <connect from="err.y" to="sample.u"/>
  <connect from="sample.y" to="pi.u"/>
  <connect from="pi.y" to="limit.u"/>
  <connect from="limit.y" to="dead.u"/>
  <connect from="dead.y" to="plant.u"/>
  <log signal="plant.y" name="y"/>
  <log signal="dead.y" name="v"/>
</diagram>
