<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 3. S0 -T1[a]-> S1, S0 -T2[b]-> S2, T1 left of T2
     (document order), priorities T2=1, T1=2. xs counts S0's exit actions. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="alternatives">
  <variable name="xs" type="int" initial="0"/>
  <step id="S0" initial="true">
    <action qualifier="X">xs = xs + 1</action>
  </step>
  <transition id="T1" from="S0" to="S1" condition="a" priority="2"/>
  <transition id="T2" from="S0" to="S2" condition="b" priority="1"/>
  <step id="S1" final="true"/>
  <step id="S2" final="true"/>
</chart>
