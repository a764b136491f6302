<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md rule 5 re-entry of a ramp. R (initial ramp of u to 10 over 1 s)
     -T1[c]-> R. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="rule 5 ramp">
  <ramp id="R" initial="true" tag="u" target="10" duration="1"/>
  <transition id="T1" from="R" to="R" condition="c"/>
</chart>
