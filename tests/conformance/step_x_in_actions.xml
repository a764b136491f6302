<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "Step attributes" (S.x inside the step's own actions).
     S0 (X: xs0 = S0.x + 10) -T1[a]-> M (S: sm = M.x + 10; A: am = M.x + 10)
     { E (S: se = E.x + 10; A: ae = E.x + 10) -TE[false]-> X } -T2-> S2 (final). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="step x in actions">
  <variable name="xs0" initial="-1"/>
  <variable name="sm" initial="-1"/>
  <variable name="am" initial="-1"/>
  <variable name="se" initial="-1"/>
  <variable name="ae" initial="-1"/>
  <step id="S0" initial="true">
    <action qualifier="X">xs0 = S0.x + 10</action>
  </step>
  <transition id="T1" from="S0" to="M" condition="a"/>
  <macrostep id="M">
    <action qualifier="S">sm = M.x + 10</action>
    <action qualifier="A">am = M.x + 10</action>
    <step id="E" enter="true">
      <action qualifier="S">se = E.x + 10</action>
      <action qualifier="A">ae = E.x + 10</action>
    </step>
    <transition id="TE" from="E" to="X" condition="false"/>
    <step id="X" exit="true"/>
  </macrostep>
  <transition id="T2" from="M" to="S2"/>
  <step id="S2" final="true"/>
</chart>
