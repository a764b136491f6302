<?xml version="1.0" encoding="UTF-8"?>
<!-- variable-after-step: variables come before chart elements -->
<!-- expect-error: Element '{urn:gradeflow:chart:1}variable': This element is not expected -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="variable order">
  <step id="S1" initial="true"/>
  <variable name="n"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
