<campaign runs="2">
  <envelope signals="x[1]" step="-1"/>
</campaign>
