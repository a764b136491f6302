<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 6, IEC 60848 rule 5. S1 -T1[c]-> S1 (self loop).
     S1 counts its S, X and P actions and holds the N name lamp. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="rule 5">
  <variable name="ns" type="int" initial="0"/>
  <variable name="nx" type="int" initial="0"/>
  <variable name="np" type="int" initial="0"/>
  <step id="S1" initial="true">
    <action qualifier="S">ns = ns + 1</action>
    <action qualifier="X">nx = nx + 1</action>
    <action qualifier="P">np = np + 1</action>
    <action qualifier="N">lamp</action>
  </step>
  <transition id="T1" from="S1" to="S1" condition="c"/>
</chart>
