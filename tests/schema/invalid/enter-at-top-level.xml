<?xml version="1.0" encoding="UTF-8"?>
<!-- enter-at-top-level: enter/exit are only allowed inside a macro step -->
<!-- expect-error: attribute 'enter': The attribute 'enter' is not allowed -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="enter at top level">
  <step id="S1" initial="true" enter="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
