<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Modes" (manual). S0 (S: u = 1, v = 1; N lamp)
     -T1[a]-> C1 (stepchange w = 3) -T2[b]-> S2 (S: u = 5; X: xv += 1) -T3[c]-> S3. v and xv are chart variables. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="manual">
  <variable name="v" type="int" initial="0"/>
  <variable name="xv" type="int" initial="0"/>
  <step id="S0" initial="true">
    <action qualifier="S">u = 1; v = 1</action>
    <action qualifier="N">lamp</action>
  </step>
  <transition id="T1" from="S0" to="C1" condition="a"/>
  <stepchange id="C1" tag="w" value="3"/>
  <transition id="T2" from="C1" to="S2" condition="b"/>
  <step id="S2">
    <action qualifier="S">u = 5</action>
    <action qualifier="X">xv = xv + 1</action>
  </step>
  <transition id="T3" from="S2" to="S3" condition="c"/>
  <step id="S3" final="true"/>
</chart>
