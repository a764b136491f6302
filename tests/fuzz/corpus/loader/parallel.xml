<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="parallel" alternatives="left-to-right">
  <variable name="n" type="int" initial="0"/>
  <step id="S0" initial="true"><action qualifier="S">n = n + 1</action></step>
  <transition id="Ts" from="S0" to="A B"/>
  <step id="A"/>
  <stepchange id="B" tag="u1" value="u1 + 0.5"/>
  <transition id="Tj" from="A B" to="M" condition="A.t &gt;= 1 and B.t &gt;= 2"/>
  <macrostep id="M" mode="semi">
    <step id="E" enter="true"><action qualifier="N">lamp</action></step>
    <transition id="TE" from="E" to="X" confirm="false" condition="E.t &gt; 5"/>
    <functiontable id="X" exit="true" tag="h1_sp">
      <point t="0" value="1"/><point t="10" value="2"/>
    </functiontable>
  </macrostep>
  <transition id="Tx" from="M" to="S0" exception="true" condition="alarm"/>
  <transition id="Tm" from="M" to="S0" priority="1"/>
</chart>
