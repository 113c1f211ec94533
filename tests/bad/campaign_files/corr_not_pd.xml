<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sigma="0.2"/>
  <vary name="L" dist="normal" mu="1" sigma="0.1"/>
  <vary name="M" dist="lognormal" mu="0" sigma="0.1"/>
  <correlation names="K L M">
    <row>1 0.9 0.9</row>
    <row>0.9 1 -0.9</row>
    <row>0.9 -0.9 1</row>
  </correlation>
</campaign>
