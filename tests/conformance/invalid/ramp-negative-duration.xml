<?xml version="1.0" encoding="UTF-8"?>
<!-- docs/chart-format.md "ramp": a constant negative duration is refused.
     expect-error: ramp duration '-2' is negative -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="ramp negative duration">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="R" condition="go"/>
  <ramp id="R" tag="u" target="1" duration="-2"/>
  <transition id="T2" from="R" to="S2" condition="R.t &gt;= 1"/>
  <step id="S2"/>
</chart>
