<?xml version="1.0" encoding="UTF-8"?>
<!-- missing-id: a step without its required id -->
<!-- expect-error: The attribute 'id' is required but missing -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="missing id">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S2"/>
  <step/>
</chart>
