<diagram schema="1" runs="4"/>
