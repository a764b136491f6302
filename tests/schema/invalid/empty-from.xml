<?xml version="1.0" encoding="UTF-8"?>
<!-- empty-from: from lists at least one step -->
<!-- expect-error: attribute 'from': [facet 'minLength'] -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="empty from">
  <step id="S1" initial="true"/>
  <transition id="T1" from="" to="S1"/>
</chart>
