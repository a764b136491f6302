<?xml version="1.0" encoding="UTF-8"?>
<!-- initial-inside-macro: initial is only allowed at the top level -->
<!-- expect-error: attribute 'initial': The attribute 'initial' is not allowed -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="initial inside macro">
  <macrostep id="M1" initial="true">
    <step id="M1_E" enter="true" exit="true" initial="true"/>
  </macrostep>
  <transition id="T1" from="M1" to="M1"/>
</chart>
