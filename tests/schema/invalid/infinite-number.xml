<?xml version="1.0" encoding="UTF-8"?>
<!-- infinite-number: numbers are finite decimal literals, not INF -->
<!-- expect-error: attribute 'x': [facet 'pattern'] The value 'INF' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="infinite number">
  <step id="S1" initial="true" x="INF"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
