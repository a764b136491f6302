<?xml version="1.0" encoding="UTF-8"?>
<!-- sfc-semantics.md 2.4 scenario 12: a parallel divergence closed by a selection convergence
     can activate the join step twice. docs/chart-format.md "Validation rules" (unsafe structures).
     expect-error: unsafe structure -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unsafe join">
  <step id="S0" initial="true"/>
  <transition id="Tsplit" from="S0" to="A B"/>
  <step id="A"/>
  <step id="B"/>
  <transition id="Ta" from="A" to="S1" condition="a"/>
  <transition id="Tb" from="B" to="S1" condition="b"/>
  <step id="S1"/>
  <transition id="Tback" from="S1" to="S0" condition="c"/>
</chart>
