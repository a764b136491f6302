<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Run states". S0 -T1[a]-> S1 -T2[b]-> S2 (S2 ends the chart).
     S0 counts its S actions in s0 (a chart variable, reset by reset) and its A actions in the
     tag a0 (tags are not reset). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="run states">
  <variable name="s0" type="int" initial="0"/>
  <step id="S0" initial="true">
    <action qualifier="S">s0 = s0 + 1</action>
    <action qualifier="A">a0 = a0 + 1</action>
  </step>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S2" condition="b"/>
  <step id="S2"/>
</chart>
