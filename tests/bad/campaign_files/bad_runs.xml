<campaign schema="1" runs="2.5">
</campaign>
