<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sigma="0.2"/>
  <vary name="K" dist="uniform" a="1" b="3"/>
</campaign>
