<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Modes" (semi). S0 -T1[a]-> S1 -T2[b] (confirm="false")-> S2
     -T3[c]-> S3. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="semi">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S2" condition="b" confirm="false"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S3" condition="c"/>
  <step id="S3" final="true"/>
</chart>
