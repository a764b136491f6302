<?xml version="1.0" encoding="UTF-8"?>
<!-- zero-max-time: max-time must be greater than zero -->
<!-- expect-error: attribute 'max-time': [facet 'pattern'] The value '0.0' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="zero max-time">
  <step id="S1" initial="true" max-time="0.0"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
