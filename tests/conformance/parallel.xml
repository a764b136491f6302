<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 5. S0 -Tgo[go]-> split (A1, B1);
     branch A: A1 -Ta[x]-> A2 (one transition); branch B: B1 -Tb1[y]-> B2 -Tb2[y]-> B3 (two);
     join Tj from A2 and B3 [z] -> S3. xa, xb count the exit actions of A2 and B3. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="parallel">
  <variable name="xa" type="int" initial="0"/>
  <variable name="xb" type="int" initial="0"/>
  <step id="S0" initial="true"/>
  <transition id="Tgo" from="S0" to="A1 B1" condition="go"/>
  <step id="A1"/>
  <transition id="Ta" from="A1" to="A2" condition="x"/>
  <step id="A2"><action qualifier="X">xa = xa + 1</action></step>
  <step id="B1"/>
  <transition id="Tb1" from="B1" to="B2" condition="y"/>
  <step id="B2"/>
  <transition id="Tb2" from="B2" to="B3" condition="y"/>
  <step id="B3"><action qualifier="X">xb = xb + 1</action></step>
  <transition id="Tj" from="A2 B3" to="S3" condition="z"/>
  <step id="S3" final="true"/>
</chart>
