<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Grade-change elements" (ramp: start, target and duration
     recorded on activation). S0 (X: u = 3) -T1[go]-> R (ramp of u to u + 2 over abs(5 - u) / 5 s)
     -T2[R.t >= 0.4]-> S2. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="ramp start">
  <step id="S0" initial="true"><action qualifier="X">u = 3</action></step>
  <transition id="T1" from="S0" to="R" condition="go"/>
  <ramp id="R" tag="u" target="u + 2" duration="abs(5 - u) / 5"/>
  <transition id="T2" from="R" to="S2" condition="R.t &gt;= 0.4"/>
  <step id="S2" final="true"/>
</chart>
