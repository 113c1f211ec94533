<campaign schema="1" runs="4">
  <vary name="Kx" dist="normal" mu="2" sigma="0.2"/>
</campaign>
