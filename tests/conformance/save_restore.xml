<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Saving and restoring" (used by save_restore_test.cc).
     S0 -T1[go]-> split (M, F); M is a semi-automatic macro step with a nested macro step Inner
     and a ramp; F is a function table with supervision; join Tj -> S_end, which loops back to S0
     once (cnt < 2) and then ends in Done. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="save restore">
  <variable name="cnt" type="int" initial="0"/>
  <variable name="acc"/>
  <step id="S0" initial="true">
    <action qualifier="N">idle_lamp</action>
  </step>
  <transition id="T1" from="S0" to="M F" condition="go"/>
  <macrostep id="M" mode="semi">
    <action qualifier="S">cnt = cnt + 1</action>
    <action qualifier="X">acc = acc + M.t</action>
    <step id="E" enter="true">
      <action qualifier="P">acc = acc + 0.5</action>
    </step>
    <transition id="Te" from="E" to="Inner" condition="E.t &gt;= 0.2"/>
    <macrostep id="Inner">
      <step id="I_E" enter="true" max-time="0.3" on-timeout="block">
        <action qualifier="N">busy</action>
      </step>
      <transition id="Ti" from="I_E" to="R" condition="I_E.t &gt;= 0.1 and proceed" confirm="false"/>
      <ramp id="R" tag="u" target="u + 2" duration="0.6"/>
      <transition id="Tr" from="R" to="I_X" condition="R.t &gt;= 0.6" confirm="false"/>
      <step id="I_X" exit="true"/>
    </macrostep>
    <transition id="Tm" from="Inner" to="X" confirm="false"/>
    <step id="X" exit="true">
      <action qualifier="N">lamp</action>
    </step>
  </macrostep>
  <functiontable id="F" tag="h" max-time="0.7">
    <point t="0" value="0"/>
    <point t="0.5" value="2"/>
    <point t="1.0" value="1"/>
  </functiontable>
  <transition id="Tf" from="F" to="G" condition="F.t &gt;= 1.2"/>
  <step id="G"/>
  <transition id="Tj" from="M G" to="S_end"/>
  <step id="S_end"/>
  <transition id="Tloop" from="S_end" to="S0" condition="cnt &lt; 2"/>
  <transition id="Tfin" from="S_end" to="Done" condition="cnt &gt;= 2"/>
  <step id="Done"/>
</chart>
