<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenarios 1 and 2. S0 (initial) -T1[a]-> S1 -T2[back]-> S0.
     order records the order of S0's X action (digit 1) and S1's S action (digit 2). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="sequence">
  <variable name="n0" type="int" initial="0"/>
  <variable name="x0" type="int" initial="0"/>
  <variable name="n1" type="int" initial="0"/>
  <variable name="order" type="int" initial="0"/>
  <step id="S0" initial="true">
    <action qualifier="S">n0 = n0 + 1</action>
    <action qualifier="X">x0 = x0 + 1; order = order * 10 + 1</action>
  </step>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1">
    <action qualifier="S">n1 = n1 + 1; order = order * 10 + 2</action>
  </step>
  <transition id="T2" from="S1" to="S0" condition="back"/>
</chart>
