<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: docs/semantics.md "IEC 61131-3 action semantics"; sfc-semantics.md 2.4
     scenario 9. S0 -T1[a]-> S -T2[S.t >= dwell]-> S2 -T3[c]-> S3 (final).
     S associates one action of each qualifier: boolean actions vN (N), vL (L 0.2), vD (D 0.2),
     vSD (SD 0.2), vDS (DS 0.2), vSL (SL 0.2), vS (S), vP (P) show Q scan by scan; body actions
     count their executions: Nb (N) and Sb (S) with their final scans, P1b, P0b, Pb (P), and an
     inline N body (ni). S3 resets the stored ones (R). -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="iec timing" actions="iec">
  <variable name="vN" type="bool"/>
  <variable name="vL" type="bool"/>
  <variable name="vD" type="bool"/>
  <variable name="vSD" type="bool"/>
  <variable name="vDS" type="bool"/>
  <variable name="vSL" type="bool"/>
  <variable name="vS" type="bool"/>
  <variable name="vP" type="bool"/>
  <variable name="nb" type="int"/>
  <variable name="nb_final" type="int"/>
  <variable name="p1" type="int"/>
  <variable name="p1_q" initial="-1"/>
  <variable name="p0" type="int"/>
  <variable name="p0_q" initial="-1"/>
  <variable name="pb" type="int"/>
  <variable name="pb_q" type="int"/>
  <variable name="sb" type="int"/>
  <variable name="sb_final" type="int"/>
  <variable name="ni" type="int"/>
  <actions>
    <action name="vN"/>
    <action name="vL"/>
    <action name="vD"/>
    <action name="vSD"/>
    <action name="vDS"/>
    <action name="vSL"/>
    <action name="vS"/>
    <action name="vP"/>
    <action name="Nb">nb = nb + 1; nb_final = nb_final + (1 - Nb.q)</action>
    <action name="P1b">p1 = p1 + 1; p1_q = P1b.q</action>
    <action name="P0b">p0 = p0 + 1; p0_q = P0b.q</action>
    <action name="Pb">pb = pb + 1; pb_q = pb_q + Pb.q</action>
    <action name="Sb">sb = sb + 1; sb_final = sb_final + (1 - Sb.q)</action>
  </actions>
  <step id="S0" initial="true"/>
  <transition id="T1" from="S0" to="S" condition="a"/>
  <step id="S">
    <action qualifier="N" action="vN"/>
    <action qualifier="L" action="vL" duration="0.2"/>
    <action qualifier="D" action="vD" duration="0.2"/>
    <action qualifier="SD" action="vSD" duration="0.2"/>
    <action qualifier="DS" action="vDS" duration="0.2"/>
    <action qualifier="SL" action="vSL" duration="0.2"/>
    <action qualifier="S" action="vS"/>
    <action qualifier="P" action="vP"/>
    <action qualifier="N" action="Nb"/>
    <action qualifier="P1" action="P1b"/>
    <action qualifier="P0" action="P0b"/>
    <action qualifier="P" action="Pb"/>
    <action qualifier="S" action="Sb"/>
    <action qualifier="N">ni = ni + 1</action>
  </step>
  <transition id="T2" from="S" to="S2" condition="S.t &gt;= dwell"/>
  <step id="S2"/>
  <transition id="T3" from="S2" to="S3" condition="c"/>
  <step id="S3" final="true">
    <action qualifier="R" action="vS"/>
    <action qualifier="R" action="vSD"/>
    <action qualifier="R" action="vDS"/>
    <action qualifier="R" action="vSL"/>
    <action qualifier="R" action="Sb"/>
  </step>
</chart>
