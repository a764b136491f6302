<?xml version="1.0" encoding="UTF-8"?>
<!-- negative-point-time: point times are not negative -->
<!-- expect-error: attribute 't': [facet 'pattern'] The value '-1' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="negative t">
  <functiontable id="F1" tag="h1_sp" initial="true">
    <point t="-1" value="12.4"/>
  </functiontable>
  <transition id="T1" from="F1" to="F1"/>
</chart>
