<?xml version="1.0" encoding="UTF-8"?>
<!--
  quadtank-a-to-b.xml: grade change A -> B of the quadruple tank (thesis section 3.7, Table 3.2),
  run against the simulated plant and its DCS (docs/plants.md, "Command line"): gradeflow run
  with the options plant quadtank and grade A, e.g. with a trend to ab.csv.

  The chart drives the DCS loops of plants/config/quadtank.json (LC1: x1 by pump 2, LC2: x2 by
  pump 1) as in the thesis, section 3.3: the optimal input trajectory is the feedforward, the
  expected level trajectory is the setpoint.
    - feedforward: the 4-segment piecewise-linear optimum (PWL4, tf = 50 s, cost 1.2148; see
      the reference solution in shared/reference/quadtank/, RESULTS.md section 4): LC2.ff = u1, LC1.ff = u2;
    - setpoints: the optimal levels x1(t), x2(t) (the continuous optimum, sampled every 5 s).
  After 50 s the tables hold grade B (u1 = 2.6209 V is reached through the loops' ff steps at
  the end), and the chart hands over when the levels have settled.

  Grade A: x1 = 7, x2 = 12 cm, u1 = 2.8870, u2 = 2.4321 V
  Grade B: x1 = 9, x2 = 12 cm, u1 = 2.6209, u2 = 3.0247 V
-->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadruple tank: grade A to grade B (plant)">
  <metadata>
    <generator>hand-written from the reference optimum (PWL4) of the A-to-B grade change</generator>
    <problem>quadruple-tank</problem>
    <grades from="A" to="B"/>
  </metadata>

  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <transition id="start_change" from="Grade_A" to="Change" condition="Grade_A.t &gt;= 10"
              label="start the grade change after 10 s" x="0" y="40"/>

  <macrostep id="Change" label="change A to B (50 s)" x="0" y="80">
    <!-- aborted: back to grade A -->
    <action qualifier="A">LC1.sp = 7; LC2.sp = 12; LC1.ff = 2.4321; LC2.ff = 2.8870</action>
    <step id="Change_enter" enter="true" x="0" y="0"/>
    <transition id="split" from="Change_enter" to="FF_u1 FF_u2 SP_x1 SP_x2" x="0" y="40"/>

    <functiontable id="FF_u1" tag="LC2.ff" label="u1 feedforward (PWL4)" x="-120" y="80">
      <point t="0" value="0.4179"/>
      <point t="12.5" value="0.9419"/>
      <point t="25" value="1.7857"/>
      <point t="37.5" value="3.0475"/>
      <point t="49.99" value="4.7562"/>
      <point t="50" value="2.6209"/>
    </functiontable>
    <functiontable id="FF_u2" tag="LC1.ff" label="u2 feedforward (PWL4)" x="-40" y="80">
      <point t="0" value="5.4993"/>
      <point t="12.5" value="5.1481"/>
      <point t="25" value="4.3130"/>
      <point t="37.5" value="2.8097"/>
      <point t="49.99" value="0.0356"/>
      <point t="50" value="3.0247"/>
    </functiontable>
    <functiontable id="SP_x1" tag="LC1.sp" label="x1 setpoint (optimal trajectory)" x="40" y="80">
      <point t="0" value="7.0000"/>
      <point t="5" value="6.7081"/>
      <point t="10" value="6.6129"/>
      <point t="15" value="6.6662"/>
      <point t="20" value="6.8342"/>
      <point t="25" value="7.0910"/>
      <point t="30" value="7.4160"/>
      <point t="35" value="7.7905"/>
      <point t="40" value="8.1958"/>
      <point t="45" value="8.6094"/>
      <point t="50" value="9.0000"/>
    </functiontable>
    <functiontable id="SP_x2" tag="LC2.sp" label="x2 setpoint (optimal trajectory)" x="120" y="80">
      <point t="0" value="12.0000"/>
      <point t="5" value="12.4173"/>
      <point t="10" value="12.7348"/>
      <point t="15" value="12.9553"/>
      <point t="20" value="13.0827"/>
      <point t="25" value="13.1210"/>
      <point t="30" value="13.0740"/>
      <point t="35" value="12.9439"/>
      <point t="40" value="12.7289"/>
      <point t="45" value="12.4206"/>
      <point t="50" value="12.0000"/>
    </functiontable>

    <transition id="tables_done" from="FF_u1 FF_u2 SP_x1 SP_x2" to="Change_exit"
                condition="FF_u1.t &gt;= 50" x="0" y="120"/>
    <step id="Change_exit" exit="true" x="0" y="160"/>
  </macrostep>

  <transition id="hand_over" from="Change" to="Grade_B"
              condition="abs(x1 - 9) &lt; 0.05 and abs(x2 - 12) &lt; 0.05 and not (LC1.alarm or LC2.alarm)"
              label="levels settled at grade B: hand over to production" x="0" y="120"/>
  <step id="Grade_B" label="Grade B in production" x="0" y="160"/>
</chart>
