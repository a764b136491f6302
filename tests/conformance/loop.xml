<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/chart-format.md "Structures" (loop / jump). S0 counts its activations in
     count; S0 -T1-> S1; S1 -Tback[count < 3]-> S0 (jump back to an earlier step);
     S1 -Tend[count >= 3]-> S2. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="loop">
  <variable name="count" type="int" initial="0"/>
  <step id="S0" initial="true"><action qualifier="S">count = count + 1</action></step>
  <transition id="T1" from="S0" to="S1"/>
  <step id="S1"/>
  <transition id="Tback" from="S1" to="S0" condition="count &lt; 3"/>
  <transition id="Tend" from="S1" to="S2" condition="count &gt;= 3"/>
  <step id="S2" final="true"/>
</chart>
