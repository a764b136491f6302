<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "IEC 61131-3 action semantics" (final scan, order within a
     scan). S0 -T1[a]-> F -T2[F.t >= 0.3]-> S2 (final). F holds, with N: an inline body that
     copies x into seen (written first in the step), the body action Fill (u1 = 3 while active,
     0 in its final scan), the boolean tag pump, and First (x = x + 1). Named actions run before
     inline bodies, so seen sees this scan's x. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="iec final scan" actions="iec">
  <variable name="runs" type="int"/>
  <variable name="x" type="int"/>
  <variable name="seen" type="int" initial="-1"/>
  <actions>
    <action name="Fill">u1 = if(Fill.q, 3, 0); runs = runs + 1</action>
    <action name="pump"/>
    <action name="First">x = x + 1</action>
  </actions>
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="F" condition="a"/>
  <step id="F">
    <action qualifier="N">seen = x</action>
    <action qualifier="N" action="Fill"/>
    <action qualifier="N" action="pump"/>
    <action qualifier="N" action="First"/>
  </step>
  <transition id="T2" from="F" to="S2" condition="F.t &gt;= 0.3"/>
  <step id="S2" final="true"/>
</chart>
