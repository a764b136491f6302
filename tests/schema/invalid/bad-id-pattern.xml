<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-id-pattern: ids must match [A-Za-z_][A-Za-z0-9_]* -->
<!-- expect-error: attribute 'id': [facet 'pattern'] The value '1st-step' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="bad id">
  <step id="1st-step" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
