<?xml version="1.0" encoding="UTF-8"?>
<!-- metadata-after-variable: metadata must come first -->
<!-- expect-error: Element '{urn:gradeflow:chart:1}metadata': This element is not expected -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="metadata order">
  <variable name="n"/>
  <metadata><generator>test</generator></metadata>
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
