<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "N actions" (phase 8). S0 -T1[a]-> S1 -T2[b]-> S2 -T3[c]-> S3,
     and a parallel part: S3 -Tp-> (P1, P2) with Tp1[d]: P1 -> P1b, Tj: P1b P2 -> S4.
     S1, S2, P1 and P2 hold the N name lamp. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="N handover">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1"><action qualifier="N">lamp</action></step>
  <transition id="T2" from="S1" to="S2" condition="b"/>
  <step id="S2"><action qualifier="N">lamp</action></step>
  <transition id="T3" from="S2" to="S3" condition="c"/>
  <step id="S3"/>
  <transition id="Tp" from="S3" to="P1 P2"/>
  <step id="P1"><action qualifier="N">lamp</action></step>
  <transition id="Tp1" from="P1" to="P1b" condition="d"/>
  <step id="P1b"/>
  <step id="P2"><action qualifier="N">lamp</action></step>
  <transition id="Tj" from="P1b P2" to="S4" condition="e"/>
  <step id="S4" final="true"/>
</chart>
