<?xml version="1.0" encoding="UTF-8"?>
<!--
  demo-gradechange.xml: a grade change on a quadruple-tank process (Johansson's laboratory
  plant: two pumps u1, u2 feed four tanks h1..h4 through two three-way valves).

    Grade A: u1 = 2.89 V, u2 = 3.00 V, h1 = 12.4 cm, h2 = 12.7 cm
    Grade B: u1 = 2.62 V, u2 = 3.15 V, h1 = 14.1 cm, h2 = 13.3 cm

  Grade_A -start_change-> Change (macro step) -hand_over-> Grade_B
    Change: Change_enter -split-> branch 1: R_u1 (ramp u1, 45 s) -u1_ramped-> C_h2sp (h2_sp step)
                                  branch 2: C_u2 (u2 step)       -u2_settled-> F_h1sp (h1_sp table)
            -join-> Change_exit

  Tags (examples/demo-tags.json): go, alarm (bool); u1, u2 [V]; h1_sp, h2_sp, h1, h2, h3, h4 [cm].
-->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadruple tank: grade A to grade B">
  <metadata>
    <generator>hand-written</generator>
    <problem>quadruple-tank</problem>
    <grades from="A" to="B"/>
  </metadata>

  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>

  <transition id="start_change" from="Grade_A" to="Change" condition="go and not alarm"
              label="operator starts the grade change" x="0" y="40"/>

  <macrostep id="Change" label="change A to B" x="0" y="80">
    <!-- on abort (operator abort command) return the pumps to grade A -->
    <action qualifier="A">u1 = 2.89; u2 = 3.00; h1_sp = 12.4; h2_sp = 12.7</action>

    <step id="Change_enter" enter="true" x="0" y="0"/>
    <transition id="split" from="Change_enter" to="R_u1 C_u2" x="0" y="40"/>

    <!-- branch 1: ramp pump 1 down from its current value, then step the tank 2 setpoint -->
    <ramp id="R_u1" tag="u1" target="2.62" duration="45" max-time="90" on-timeout="alarm"
          label="ramp u1 to 2.62 V over 45 s" x="-80" y="80"/>
    <transition id="u1_ramped" from="R_u1" to="C_h2sp" condition="R_u1.t &gt;= 45" confirm="false"
                x="-80" y="120"/>
    <stepchange id="C_h2sp" tag="h2_sp" value="13.3" label="h2 setpoint to 13.3 cm" x="-80" y="160"/>

    <!-- branch 2: step pump 2 up, let it settle, then move the tank 1 setpoint along a profile -->
    <stepchange id="C_u2" tag="u2" value="3.15" label="u2 to 3.15 V" x="80" y="80"/>
    <transition id="u2_settled" from="C_u2" to="F_h1sp" condition="C_u2.t &gt;= 10" confirm="false"
                x="80" y="120"/>
    <functiontable id="F_h1sp" tag="h1_sp" label="h1 setpoint profile 12.4 to 14.1 cm" x="80" y="160">
      <point t="0" value="12.4"/>
      <point t="30" value="13.0"/>
      <point t="90" value="14.1"/>
    </functiontable>

    <transition id="join" from="C_h2sp F_h1sp" to="Change_exit"
                condition="F_h1sp.t &gt;= 90 and max(h1, h2, h3, h4) &lt; 19" x="0" y="200"/>
    <step id="Change_exit" exit="true" x="0" y="240"/>
  </macrostep>

  <transition id="hand_over" from="Change" to="Grade_B"
              condition="abs(h1 - h1_sp) &lt; 0.3 and abs(h2 - h2_sp) &lt; 0.3 and not alarm"
              label="levels settled: hand over to production" x="0" y="120"/>

  <step id="Grade_B" label="Grade B in production" x="0" y="160"/>
</chart>
