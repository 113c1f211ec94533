<campaign schema="1" runs="4">
  <vary name="K" dist="truncnormal" mu="2" sigma="0.2" a="1"/>
</campaign>
