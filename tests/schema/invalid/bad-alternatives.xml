<?xml version="1.0" encoding="UTF-8"?>
<!-- bad-alternatives: alternatives must be fire-all, left-to-right or priority -->
<!-- expect-error: attribute 'alternatives': [facet 'enumeration'] The value 'random' -->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="bad alternatives" alternatives="random">
  <step id="S1" initial="true"/>
  <transition id="T1" from="S1" to="S1"/>
</chart>
