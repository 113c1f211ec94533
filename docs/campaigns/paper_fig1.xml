<!-- A dispersed Fig. 1 campaign (docs/montecarlo.md, "Campaign files"): the vehicle of
     diagrams/paper_fig1.xml with its mass, pitch inertia, centre of mass, thrust, thrust
     misalignment, aerodynamic coefficients and wind dispersed; mass and inertia correlated (a
     heavier vehicle is a longer-loaded one). paper_fig1.json is the same campaign in JSON.
     How to run it: docs/montecarlo.md.
     The dispersions are illustrative (about 1-3 % on the structure, 2 % on thrust, 10 % on
     the aerodynamics), not a vehicle's data. -->
<campaign schema="1" runs="200" seed="2026" jobs="2" output="fig1_mc" stats_at="5 10 20"
          percentiles="1 5 50 95 99">
  <!-- 33 t nominal (M0 = 11 m_st), 1 % sd -->
  <vary name="M0" dist="normal" mu="33000" sigma="330"/>
  <!-- 2.97e6 kg m^2 nominal (the diagram's Iyy, e^14.904), log-normal: always positive, 3 % sd -->
  <vary name="Iyy" dist="lognormal" mu="14.904072510778882" sigma="0.03"/>
  <correlation names="M0 Iyy">
    <row>1   0.7</row>
    <row>0.7 1</row>
  </correlation>
  <!-- centre of mass 15 m from the nose, within +-0.3 m -->
  <vary name="x_cg" dist="truncnormal" mu="15" sigma="0.15" a="14.7" b="15.3"/>
  <!-- thrust 600 kN, 2 % sd -->
  <vary name="T" dist="normal" mu="6e5" sigma="12000"/>
  <!-- thrust misalignment: the thrust line 1 mrad (0.057 deg) off the engine axis, 1 sd -->
  <vary name="eps_T" dist="normal" mu="0" sigma="0.001"/>
  <!-- the aerodynamic normal-force slopes: the diagram's forces are qbar S_ref cn_i alpha_i, so
       S_ref (7 m^2 nominal) scales every station's cn_i by one factor; 10 % sd, within +-30 % -->
  <vary name="S_ref" dist="truncnormal" mu="7" sigma="0.7" a="4.9" b="9.1"/>
  <!-- the steady wind component, anywhere from 0 to 10 m/s -->
  <vary name="W_const" dist="uniform" a="0" b="10"/>
  <!-- the gust intensity: one of three turbulence levels, the middle one most likely -->
  <vary name="sigma_v" dist="discrete" values="1.5 3 6" weights="1 2 1"/>
  <simulation stop_time="20"/>
  <!-- per-run metrics: the attitude and angle-of-attack peaks, the actuator's use of its
       0.1 rad travel, when the attitude first passes 0.0045 rad (90 % of the 0.005 rad step
       commanded at 5 s; a strong steady wind gets there before the step), the attitude
       error after it, and the aerodynamic pitching moment's peak -->
  <metric name="theta_peak" value="max_abs(theta)"/>
  <metric name="alpha_peak" value="max_abs(alpha)"/>
  <metric name="delta_peak" value="max_abs(delta)"/>
  <metric name="delta_near_stop" value="time_above(delta, 0.09)"/>
  <metric name="t_4p5mrad" value="first_above(theta, 0.0045)"/>
  <metric name="theta_rms_late" value="rms(theta, 10, 20)"/>
  <metric name="My_aero_peak" value="max_abs(My_aero)"/>
  <!-- percentile bands of the attitude, the angle of attack and the deflection, every 0.1 s -->
  <envelope signals="theta alpha delta" step="0.1"/>
</campaign>
