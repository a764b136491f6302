<?xml version="1.0" encoding="UTF-8"?>
<!-- Conformance: macro steps three deep with exception transitions at two levels.
     Top: S0 -T0[go]-> Outer -T_done-> S_done; exception TO_exc[exc_out] Outer -> Recover.
     Outer: O_E (enter) -TO1-> Middle -TO2-> O_X (exit).
     Middle: M_E (enter) -TM1-> Inner -TM2-> M_X (exit); exception TI_exc[exc_in] Inner -> M_X.
     Inner: I_E (enter) -TI1[fin]-> I_X (exit).
     Every step counts its X actions in x_<id> and A actions in a_<id>. -->
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="macro nested">
  <step id="S0" initial="true"/>
  <transition id="T0" from="S0" to="Outer" condition="go"/>
  <macrostep id="Outer">
    <action qualifier="X">x_outer = x_outer + 1</action>
    <action qualifier="A">a_outer = a_outer + 1</action>
    <step id="O_E" enter="true"/>
    <transition id="TO1" from="O_E" to="Middle"/>
    <macrostep id="Middle">
      <action qualifier="X">x_middle = x_middle + 1</action>
      <action qualifier="A">a_middle = a_middle + 1</action>
      <step id="M_E" enter="true"/>
      <transition id="TM1" from="M_E" to="Inner"/>
      <macrostep id="Inner">
        <action qualifier="X">x_inner = x_inner + 1</action>
        <action qualifier="A">a_inner = a_inner + 1</action>
        <step id="I_E" enter="true">
          <action qualifier="X">x_ie = x_ie + 1</action>
          <action qualifier="A">a_ie = a_ie + 1</action>
        </step>
        <transition id="TI1" from="I_E" to="I_X" condition="fin"/>
        <step id="I_X" exit="true">
          <action qualifier="X">x_ix = x_ix + 1</action>
          <action qualifier="A">a_ix = a_ix + 1</action>
        </step>
      </macrostep>
      <transition id="TM2" from="Inner" to="M_X"/>
      <transition id="TI_exc" from="Inner" to="M_X" exception="true" condition="exc_in"/>
      <step id="M_X" exit="true"/>
    </macrostep>
    <transition id="TO2" from="Middle" to="O_X"/>
    <step id="O_X" exit="true"/>
  </macrostep>
  <transition id="T_done" from="Outer" to="S_done"/>
  <transition id="TO_exc" from="Outer" to="Recover" exception="true" condition="exc_out"/>
  <step id="S_done" final="true"/>
  <step id="Recover" final="true"/>
</chart>
