<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Action qualifiers". S0 -T1[a]-> Q -T2[b]-> S2 -T3[c]-> S0.
     Q has one action of each qualifier: S counts in s, X in x, P in p, A in ab, N holds lamp.
     Q's S action also records p (0 unless P ran before), its X action records p at exit. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="qualifiers">
  <variable name="s" type="int" initial="0"/>
  <variable name="x" type="int" initial="0"/>
  <variable name="p" type="int" initial="0"/>
  <variable name="ab" type="int" initial="0"/>
  <variable name="p_at_s" initial="-1"/>
  <variable name="p_at_x" initial="-1"/>
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="Q" condition="a"/>
  <step id="Q">
    <action qualifier="S">s = s + 1; p_at_s = p</action>
    <action qualifier="X">x = x + 1; p_at_x = p</action>
    <action qualifier="P">p = p + 1</action>
    <action qualifier="A">ab = ab + 1</action>
    <action qualifier="N">lamp</action>
  </step>
  <transition id="T2" from="Q" to="S2" condition="b"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S0" condition="c"/>
</chart>
