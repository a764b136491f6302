<?xml version="1.0" encoding="UTF-8"?>
<!-- sfc-semantics.md 2.4 scenario 12: a jump out of a parallel branch back before the split lets
     the split activate a branch step that is still active. docs/chart-format.md "Validation rules".
     expect-error: unsafe structure -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unsafe jump">
  <step id="S0" initial="true"/>
  <transition id="Tsplit" from="S0" to="A1 B1"/>
  <step id="A1"/>
  <transition id="Ta" from="A1" to="A2" condition="a"/>
  <step id="A2"/>
  <transition id="Tjump" from="A2" to="S0" condition="j"/>
  <step id="B1"/>
  <transition id="Tb" from="B1" to="B2" condition="b"/>
  <step id="B2"/>
  <transition id="Tj" from="A2 B2" to="S3"/>
  <step id="S3"/>
</chart>
