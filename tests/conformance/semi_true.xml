<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Modes" (a request ends with one closing event).
     S0 -T1[true]-> S1 (final). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="semi true">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="true"/>
  <step id="S1" final="true"/>
</chart>
