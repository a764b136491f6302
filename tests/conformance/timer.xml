<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: step times in conditions. S0 -T1[S0.t >= 0.35]-> S1 -T2[S1.t > 0.25]-> S2
     -T3[S2.t >= 0.15 and again]-> S0. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="timer">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="S0.t &gt;= 0.35"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S2" condition="S1.t &gt; 0.25"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S0" condition="S2.t &gt;= 0.15 and again"/>
</chart>
