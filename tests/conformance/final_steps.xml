<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "The scan" phase 10 (final steps). S0 -T1[a]-> S1 (final),
     S0 -T2[b]-> S2 (no outgoing transition, not final: the loader warns). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="final steps" alternatives="left-to-right">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="a"/>
  <transition id="T2" from="S0" to="S2" condition="b"/>
  <step id="S1" final="true"/>
  <step id="S2"/>
</chart>
