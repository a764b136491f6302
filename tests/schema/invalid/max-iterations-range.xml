<?xml version="1.0" encoding="UTF-8"?>
<!-- max-iterations-range: max-iterations is 1..10000 -->
<!-- expect-error: attribute 'max-iterations': [facet 'pattern'] The value '10001' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="max iterations" evolution="until-stable" max-iterations="10001">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
