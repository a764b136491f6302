<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "transient evolution" loop limit. until-stable with
     max-iterations 5: S0 -T1[go]-> S1 -T2-> S2 -T3-> S1 never stabilises. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="stable loop"
       evolution="until-stable" max-iterations="5">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S1" condition="go"/>
  <step id="S1"/>
  <transition id="T2" from="S1" to="S2"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S1"/>
</chart>
