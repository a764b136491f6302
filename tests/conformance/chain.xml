<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 4. S0 -T1[a]-> S1 -T2[v >= 1]-> S2, where v is set
     by S1's own S action (so T2 is true as soon as S1 is active; under until-stable this also
     shows that assignments are visible to the next iteration). S1 counts its S, X and P actions
     and holds the N name n1. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="chain">
  <variable name="v" type="int" initial="0"/>
  <variable name="s1" type="int" initial="0"/>
  <variable name="x1" type="int" initial="0"/>
  <variable name="p1" type="int" initial="0"/>
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1">
    <action qualifier="S">s1 = s1 + 1; v = 1</action>
    <action qualifier="X">x1 = x1 + 1</action>
    <action qualifier="P">p1 = p1 + 1</action>
    <action qualifier="N">n1</action>
  </step>
  <transition id="T2" from="S1" to="S2" condition="v &gt;= 1"/>
  <step id="S2" final="true"/>
</chart>
