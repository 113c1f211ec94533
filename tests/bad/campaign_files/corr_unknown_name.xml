<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sigma="0.2"/>
  <correlation names="K Q">
    <row>1 0.5</row>
    <row>0.5 1</row>
  </correlation>
</campaign>
