<?xml version="1.0" encoding="UTF-8"?>
<!-- duplicate-variable: variable names are unique -->
<!-- expect-error: Duplicate key-sequence ['count'] -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="duplicate variable">
  <variable name="count" type="int"/>
  <variable name="count" type="real"/>
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
