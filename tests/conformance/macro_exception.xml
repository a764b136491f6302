<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: sfc-semantics.md 2.4 scenario 7. S0 -Tin[go]-> M; macro step M: E (enter)
     -Te[e1]-> I1 -Ti1[i1]-> I2 -Ti2[i2]-> X (exit); ordinary T_out[done] M -> S1; exception
     T_exc[alarm] M -> S2; S2 -Tback[back]-> S0. Steps record their S (s_), X (x_) and
     A (a_) actions in tags. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="macro exception">
  <step id="S0" initial="true"/>
  <transition id="Tin" from="S0" to="M" condition="go"/>
  <macrostep id="M">
    <action qualifier="S">s_m = s_m + 1</action>
    <action qualifier="X">x_m = x_m + 1</action>
    <action qualifier="A">a_m = a_m + 1</action>
    <step id="E" enter="true">
      <action qualifier="A">a_e = a_e + 1</action>
    </step>
    <transition id="Te" from="E" to="I1" condition="e1"/>
    <step id="I1">
      <action qualifier="X">x_i1 = x_i1 + 1</action>
      <action qualifier="A">a_i1 = a_i1 + 1</action>
    </step>
    <transition id="Ti1" from="I1" to="I2" condition="i1"/>
    <step id="I2"/>
    <transition id="Ti2" from="I2" to="X" condition="i2"/>
    <step id="X" exit="true">
      <action qualifier="X">x_x = x_x + 1</action>
      <action qualifier="A">a_x = a_x + 1</action>
    </step>
  </macrostep>
  <transition id="T_out" from="M" to="S1" condition="done"/>
  <transition id="T_exc" from="M" to="S2" exception="true" condition="alarm"/>
  <step id="S1" final="true"/>
  <step id="S2"/>
  <transition id="Tback" from="S2" to="S0" condition="back"/>
</chart>
