<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Modes" (override per macro step). S0 -T1[a]-> M
     (mode="semi": E -Te[b]-> X) -T2[c]-> S2. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="macro mode">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="M" condition="a"/>
  <macrostep id="M" mode="semi">
    <step id="E" enter="true"/>
    <transition id="Te" from="E" to="X" condition="b"/>
    <step id="X" exit="true"/>
  </macrostep>
  <transition id="T2" from="M" to="S2" condition="c"/>
  <step id="S2" final="true"/>
</chart>
