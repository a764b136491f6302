<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Modes" (manual: operator firings and step switching that do
     not take effect lapse). S0 -Ta[a]-> S1 -Tc[c]-> S3 (final), S0 -Tb[b]-> S2 -Td[d]-> S3;
     left-to-right. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="manual alternatives" alternatives="left-to-right">
  <step id="S0" initial="true"/>
  <transition id="Ta" from="S0" to="S1" condition="a"/>
  <transition id="Tb" from="S0" to="S2" condition="b"/>
  <step id="S1"/>
  <step id="S2"/>
  <transition id="Tc" from="S1" to="S3" condition="c"/>
  <transition id="Td" from="S2" to="S3" condition="d"/>
  <step id="S3" final="true"/>
</chart>
