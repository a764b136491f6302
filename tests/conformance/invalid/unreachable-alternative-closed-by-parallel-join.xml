<?xml version="1.0" encoding="UTF-8"?>
<!-- sfc-semantics.md 2.4 scenario 12: a selection divergence closed by a simultaneous convergence
     can never fire its join. docs/chart-format.md "Validation rules" (unreachable structures).
     expect-error: unreachable structure -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="unreachable">
  <step id="S0" initial="true"/>
  <transition id="Ta" from="S0" to="A" condition="a"/>
  <transition id="Tb" from="S0" to="B" condition="not a"/>
  <step id="A"/>
  <step id="B"/>
  <transition id="Tj" from="A B" to="S1"/>
  <step id="S1"/>
</chart>
