<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Grade-change elements" (ramp). S0 -T1[go]-> R (ramp of u to
     2.62 over 0.5 s) -T2[R.t >= 0.5 and not keep]-> S2; R -T3[early]-> S3;
     S0 -T0[zgo]-> RZ (ramp of w to 5 over 0 s) -T4[leave]-> S2. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="ramp">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="R" condition="go"/>
  <transition id="T0" from="S0" to="RZ" condition="zgo"/>
  <ramp id="R" tag="u" target="2.62" duration="0.5"/>
  <transition id="T2" from="R" to="S2" condition="R.t &gt;= 0.5 and not keep"/>
  <transition id="T3" from="R" to="S3" condition="early"/>
  <ramp id="RZ" tag="w" target="5" duration="0"/>
  <transition id="T4" from="RZ" to="S2" condition="leave"/>
  <step id="S2" final="true"/>
  <step id="S3" final="true"/>
</chart>
