<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="errors">
  <step id="A" initial="maybe" colour="red"><action qualifier="L">x = 1 +</action></step>
  <transition id="A" from="A Nowhere" to="" condition="A &gt; 1"/>
  <ramp id="R" tag="u" target="2 * * 3" duration="max(1)"/>
  <wibble/>
</chart>
