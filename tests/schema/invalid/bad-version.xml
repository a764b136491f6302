<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-version: major version 2 is not this namespace's format -->
<!-- expect-error: attribute 'version': [facet 'pattern'] The value '2.0' -->
<chart xmlns="urn:gradeflow:chart:1" version="2.0" name="bad version">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
