<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "IEC 61131-3 action semantics" (S, R; R overriding);
     sfc-semantics.md 2.4 scenario 9 ("if S and R-step active together R dominates").
     S0 -T1[a]-> parallel A, B. A sets lamp and Store (S); B resets them (R).
     B -T2[b]-> B2; A -T3[c]-> A2; B2 -T4[d]-> B3, which resets them again; A2 B3 -T5[e]-> End. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="iec reset" actions="iec">
  <variable name="lamp" type="bool"/>
  <variable name="st" type="int"/>
  <variable name="st_final" type="int"/>
  <actions>
    <action name="lamp"/>
    <action name="Store">st = st + 1; st_final = st_final + (1 - Store.q)</action>
  </actions>
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="A B" condition="a"/>
  <step id="A">
    <action qualifier="S" action="lamp"/>
    <action qualifier="S" action="Store"/>
  </step>
  <step id="B">
    <action qualifier="R" action="lamp"/>
    <action qualifier="R" action="Store"/>
  </step>
  <transition id="T2" from="B" to="B2" condition="b"/>
  <step id="B2"/>
  <transition id="T3" from="A" to="A2" condition="c"/>
  <step id="A2"/>
  <transition id="T4" from="B2" to="B3" condition="d"/>
  <step id="B3">
    <action qualifier="R" action="lamp"/>
    <action qualifier="R" action="Store"/>
  </step>
  <transition id="T5" from="A2 B3" to="End" condition="e"/>
  <step id="End" final="true"/>
</chart>
