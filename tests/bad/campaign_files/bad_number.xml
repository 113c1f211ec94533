<campaign schema="1" runs="4">
  <vary name="K" dist="uniform" a="1" b="2x"/>
</campaign>
