<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Grade-change elements" (functiontable). S0 -T1[go]-> F
     (tag h; points (0.1, 1) (0.3, 2) (0.4, 2) (0.5, 5) (0.7, 3)) -T2[F.t >= 0.7 and not keep]-> S2. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="function table">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="F" condition="go"/>
  <functiontable id="F" tag="h">
    <point t="0.1" value="1"/>
    <point t="0.3" value="2"/>
    <point t="0.4" value="2"/>
    <point t="0.5" value="5"/>
    <point t="0.7" value="3"/>
  </functiontable>
  <transition id="T2" from="F" to="S2" condition="F.t &gt;= 0.7 and not keep"/>
  <step id="S2" final="true"/>
</chart>
