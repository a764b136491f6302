<?xml version="1.0" encoding="UTF-8"?>
<!-- docs/chart-format.md "macrostep": the enter and the exit step of a macro step are two
     different steps; a macro step whose only inner step is both is refused.
     expect-error: is both the enter and the exit step of the macro step -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="macro enter is exit">
  <step id="S0" initial="true"/>
  <transition id="T0" from="S0" to="M"/>
  <macrostep id="M">
    <step id="E" enter="true" exit="true"/>
  </macrostep>
  <transition id="T1" from="M" to="S1"/>
  <step id="S1"/>
</chart>
