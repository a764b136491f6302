<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "transient evolution" loop limit boundary. until-stable with
     max-iterations 3: S0 -T1[go]-> S1 -T2-> S2 -T3-> S3 -T4[stop_here]-> S4 stabilises in S3
     after exactly 3 firing iterations. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="stable chain"
       evolution="until-stable" max-iterations="3">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="go"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S2"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S3"/>
  <step id="S3"/>
  <transition id="T4" from="S3" to="S4" condition="stop_here"/>
  <step id="S4" final="true"/>
</chart>
