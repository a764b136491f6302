<?xml version="1.0" encoding="UTF-8"?>
<!-- duplicate-id: a step id used twice (one id space across macro levels) -->
<!-- expect-error: Duplicate key-sequence ['S1'] -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="duplicate id">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="M1"/>
  <macrostep id="M1">
    <step id="S1" enter="true" exit="true"/>
  </macrostep>
  <transition id="T2" from="M1" to="S1"/>
</chart>
