<?xml version="1.0" encoding="UTF-8"?>
<!-- ramp-missing-duration: ramp needs tag, target and duration -->
<!-- expect-error: The attribute 'duration' is required but missing -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="ramp">
  <ramp id="R1" initial="true" tag="u1" target="2.62"/>
  <transition id="T1" from="R1" to="R1"/>
</chart>
