<campaign schema="1" runs="4">
  <vary name="K" dist="normal" mu="2" sigma="0.2"/>
  <set name="K" value="3"/>
</campaign>
