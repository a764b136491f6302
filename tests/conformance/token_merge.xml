<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "A step deactivated and activated in the same scan" (a second
     token on an active step). S0 -T0[go]-> P Q; P -Tp[p]-> J; Q -Tq[q]-> J (final): parallel
     branches closed by an alternative join, unsafe. The cases load it with a structure-check
     budget too small to find it (max-markings=1), as a chart too large to explore would be. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="token merge">
  <step id="S0" initial="true"/>
  <transition id="T0" from="S0" to="P Q" condition="go"/>
  <step id="P"/>
  <step id="Q"/>
  <transition id="Tp" from="P" to="J" condition="p"/>
  <transition id="Tq" from="Q" to="J" condition="q"/>
  <step id="J" final="true"/>
</chart>
