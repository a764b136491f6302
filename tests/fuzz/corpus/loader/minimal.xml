<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="minimal">
  <step id="A" initial="true"/>
  <transition id="T1" from="A" to="B" condition="go"/>
  <step id="B"/>
  <transition id="T2" from="B" to="A" condition="B.t &gt; 1"/>
</chart>
