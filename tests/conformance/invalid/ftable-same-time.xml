<?xml version="1.0" encoding="UTF-8"?>
<!-- docs/chart-format.md "functiontable": the times of the points increase strictly; two points
     at the same time are refused.
     expect-error: function table points 2 and 3 have the same time t=0.5 -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="function table same time">
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="F" condition="go"/>
  <functiontable id="F" tag="h">
    <point t="0" value="1"/>
    <point t="0.5" value="2"/>
    <point t="0.5" value="5"/>
  </functiontable>
  <transition id="T2" from="F" to="S2" condition="F.t &gt;= 1"/>
  <step id="S2"/>
</chart>
