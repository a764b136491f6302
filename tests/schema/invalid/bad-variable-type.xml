<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-variable-type: a variable type is real, int or bool -->
<!-- expect-error: attribute 'type': [facet 'enumeration'] The value 'double' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="variable type">
  <variable name="n" type="double"/>
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
