<campaign schema="1" runs="4">
  <vari name="K" dist="normal" mu="2" sigma="0.2"/>
</campaign>
