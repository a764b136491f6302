<?xml version="1.0" encoding="UTF-8"?>
<!-- sfc-semantics.md 2.4 scenario 12: a chart without an initial step is an error.
     docs/chart-format.md "Validation rules" (no initial step at the top level).
     expect-error: no initial step -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="no initial">
  <step id="S0"/>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S0" condition="b"/>
</chart>
