<campaign runs="2">
  <metric name="p" value="peak(x)"/>
</campaign>
