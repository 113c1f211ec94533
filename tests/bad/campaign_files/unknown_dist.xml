<campaign schema="1" runs="4">
  <vary name="K" dist="normla" mu="2" sigma="0.2"/>
</campaign>
