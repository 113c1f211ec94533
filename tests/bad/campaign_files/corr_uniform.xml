<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sigma="0.2"/>
  <vary name="L" dist="uniform" a="0" b="1"/>
  <correlation names="K L">
    <row>1 0.5</row>
    <row>0.5 1</row>
  </correlation>
</campaign>
