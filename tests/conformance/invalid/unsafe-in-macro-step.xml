<?xml version="1.0" encoding="UTF-8"?>
<!-- docs/chart-format.md "Validation rules": the unsafe check explores each level, so a parallel
     split closed by an alternative join inside a macro step is refused too.
     expect-error: unsafe structure -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unsafe in macro">
  <step id="S0" initial="true"/>
  <transition id="T0" from="S0" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true"/>
    <transition id="Tsplit" from="E" to="A B"/>
    <step id="A"/>
    <step id="B"/>
    <transition id="Ta" from="A" to="X" condition="a"/>
    <transition id="Tb" from="B" to="X" condition="b"/>
    <step id="X" exit="true"/>
  </macrostep>
  <transition id="T1" from="M" to="S1"/>
  <step id="S1"/>
</chart>
