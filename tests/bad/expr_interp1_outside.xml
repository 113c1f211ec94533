<!-- interp1 outside its table: MATLAB would give NaN, limber refuses (a NaN parameter would be
     a silently wrong number). -->
<diagram schema="1" name="expr_interp1_outside">
  <parameters>
    <param name="mach" value="[0 0.8 1.2 2]"/>
    <param name="cna" value="[2.1 2.6 3.0 2.4]"/>
  </parameters>
  <block name="c" type="Constant"><param name="value" value="interp1(mach, cna, 2.5)"/></block>
</diagram>
