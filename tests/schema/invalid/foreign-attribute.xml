<?xml version="1.0" encoding="UTF-8"?>
<!-- foreign-attribute: foreign attributes are not allowed on chart elements -->
<!-- expect-error: attribute 'color': The attribute 'color' is not allowed -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="foreign attribute">
  <step id="S1" initial="true" color="red"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
