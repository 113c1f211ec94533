<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sgima="0.2"/>
</campaign>
