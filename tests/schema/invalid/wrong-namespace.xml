<?xml version="1.0" encoding="UTF-8"?>
<!-- wrong-namespace: the chart must be in the urn:gradeflow:chart:1 namespace -->
<!-- expect-error: No matching global declaration available for the validation root -->
<chart xmlns="urn:gradeflow:chart:2" version="1.0" name="wrong namespace">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
