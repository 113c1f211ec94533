<!-- y = y^3 has three solutions, -1, 0 and 1; the LoopGuess block chooses where the solver
     starts (parameter g0, 0 by default): from 0.9 it finds 1, from -0.9 it finds -1. -->
<diagram schema="1" name="guess">
  <parameters>
    <param name="g0" value="0"/>
  </parameters>
  <simulation stop_time="1" solver="rk4" step="0.1" output_step="0.5"/>
  <block name="f" type="Fcn"><param name="expr" value="u^3"/></block>
  <block name="start" type="LoopGuess"><param name="guess" value="g0"/></block>
  <connect from="f.y" to="start.u"/>
  <connect from="start.y" to="f.u"/>
  <log signal="f.y" name="y"/>
</diagram>
