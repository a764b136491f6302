<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-qualifier: IEC 61131-3 qualifier P1 is reserved, not part of format 1.0 -->
<!-- expect-error: attribute 'qualifier': [facet 'enumeration'] The value 'P1' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="bad qualifier">
  <step id="S1" initial="true">
    <action qualifier="P1">u1 = 2.5</action>
  </step>
  <transition id="T1" from="S1" to="S1"/>
</chart>
