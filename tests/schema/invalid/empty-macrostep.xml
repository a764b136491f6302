<?xml version="1.0" encoding="UTF-8"?>
<!-- empty-macrostep: a macro step holds at least one step -->
<!-- expect-error: Element '{urn:gradeflow:chart:1}macrostep': Missing child element(s) -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="empty macro">
  <macrostep id="M1" initial="true">
    <action qualifier="S">n = 1</action>
  </macrostep>
  <transition id="T1" from="M1" to="M1"/>
</chart>
