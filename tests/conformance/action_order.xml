<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "The scan" (two-phase: marks from start-of-scan values;
     periodic actions in document order; written values visible to the following actions).
     S0 (S: a = 1; b = a + 1) -T1[go]-> split (A, B); A (P: pa = pa + 1) -TA[go2]-> A2
     (S: flag = 1); B (P: pb = pa * 10) -TB[flag == 0 and go2]-> B2; join TJ: A2 B2 -> S3. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="action order">
  <variable name="a"/>
  <variable name="b"/>
  <variable name="pa"/>
  <variable name="pb"/>
  <variable name="flag"/>
  <step id="S0" initial="true"><action qualifier="S">a = 1; b = a + 1</action></step>
  <transition id="T1" from="S0" to="A B" condition="go"/>
  <step id="A"><action qualifier="P">pa = pa + 1</action></step>
  <transition id="TA" from="A" to="A2" condition="go2"/>
  <step id="A2"><action qualifier="S">flag = 1</action></step>
  <step id="B"><action qualifier="P">pb = pa * 10</action></step>
  <transition id="TB" from="B" to="B2" condition="flag == 0 and go2"/>
  <step id="B2"/>
  <transition id="TJ" from="A2 B2" to="S3"/>
  <step id="S3" final="true"/>
</chart>
