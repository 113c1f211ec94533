<campaign schema="1" runs="4">
  <vary name="K" dist="lognormal" mu="0" sigma="-1"/>
</campaign>
