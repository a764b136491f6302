<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Resolve", priority policy: the lowest priority number wins,
     transitions without a priority rank last, equal priorities go by document order.
     All four conditions are the tag go. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="priority ties" alternatives="priority">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="go"/>
  <transition id="T2" from="S0" to="S2" condition="go" priority="5"/>
  <transition id="T3" from="S0" to="S3" condition="go" priority="5"/>
  <transition id="T4" from="S0" to="S4" condition="go" priority="7"/>
  <step id="S1" final="true"/>
  <step id="S2" final="true"/>
  <step id="S3" final="true"/>
  <step id="S4" final="true"/>
</chart>
