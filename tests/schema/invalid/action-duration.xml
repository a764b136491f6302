<?xml version="1.0" encoding="UTF-8"?>
<!-- action-duration: the IEC duration attribute of actions is reserved -->
<!-- expect-error: attribute 'duration': The attribute 'duration' is not allowed -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="action duration">
  <step id="S1" initial="true">
    <action qualifier="S" duration="5">u1 = 2.5</action>
  </step>
  <transition id="T1" from="S1" to="S1"/>
</chart>
