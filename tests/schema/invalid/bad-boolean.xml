<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-boolean: booleans are true or false, not yes/1 -->
<!-- expect-error: attribute 'confirm': [facet 'enumeration'] The value 'yes' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="bad boolean">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1" confirm="yes"/>
</chart>
