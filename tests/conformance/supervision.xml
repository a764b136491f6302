<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 11, docs/semantics.md "Step supervision".
     S0 -T1[go]-> split (W, P1); W (max-time 0.5, block) -Tw[done]-> W2;
     P1 (max-time 0.15, alarm only) -Tp[P1.t > 0.25]-> P2; join Tj: W2 P2 -> End. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="supervision">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="W P1" condition="go"/>
  <step id="W" max-time="0.5" on-timeout="block"/>
  <transition id="Tw" from="W" to="W2" condition="done"/>
  <step id="W2"/>
  <step id="P1" max-time="0.15" on-timeout="alarm"/>
  <transition id="Tp" from="P1" to="P2" condition="P1.t &gt; 0.25"/>
  <step id="P2"/>
  <transition id="Tj" from="W2 P2" to="End"/>
  <step id="End" final="true"/>
</chart>
