<?xml version="1.0" encoding="UTF-8"?>
<!-- unknown-element: an element that is not part of the format -->
<!-- expect-error: Element '{urn:gradeflow:chart:1}wait': This element is not expected -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unknown element">
  <step id="S1" initial="true"/>
  <wait id="W1" seconds="10"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
