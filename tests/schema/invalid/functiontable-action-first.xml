<?xml version="1.0" encoding="UTF-8"?>
<!-- functiontable-action-first: a function table needs at least one point, and points come before actions -->
<!-- expect-error: Element '{urn:gradeflow:chart:1}action': This element is not expected. Expected is ( {urn:gradeflow:chart:1}point ) -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="function table">
  <functiontable id="F1" tag="h1_sp" initial="true">
    <action qualifier="S">n = 1</action>
    <point t="0" value="12.4"/>
  </functiontable>
  <transition id="T1" from="F1" to="F1"/>
</chart>
