<?xml version="1.0" encoding="UTF-8"?>
<!--
  quadtank-mpc-step.xml: a set point change of the quadruple tank under MPC (the DCS
  configuration quadtank-mpc: one MPC drives both pumps, thesis Table 4.2, thesis-ch4 tank).
  The chart ramps the MPC's set point of y1 (level 1 by 0.5 V/cm) by +3 V (+6 cm) over 120 s,
  holds y2, and hands over when both are within 0.01 V of their set points with no MPC alarm.
  Run it with the plant quadtank, configuration thesis-ch4, DCS quadtank-mpc, grade P0
  (docs/mpc.md "The MPC block").
-->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadruple tank under MPC: level 1 up 6 cm">
  <metadata>
    <generator>hand-written</generator>
    <problem>quadtank thesis-ch4 under MPC</problem>
  </metadata>

  <step id="At_P0" initial="true" label="at the Table 4.1 point" x="0" y="0"/>
  <transition id="begin" from="At_P0" to="Ramp_y1" condition="MPC.mode == 1 and not MPC.alarm"
              label="the MPC is in auto" x="0" y="40"/>
  <ramp id="Ramp_y1" tag="MPC.y1_sp" target="7.1222" duration="120" max-time="240" on-timeout="alarm"
        label="y1 set point +3 V over 120 s" x="0" y="80"/>
  <transition id="ramped" from="Ramp_y1" to="Settle" condition="Ramp_y1.t &gt;= 120" confirm="false"
              x="0" y="120"/>
  <step id="Settle" label="the MPC settles the levels" x="0" y="160"/>
  <transition id="hand_over" from="Settle" to="Done"
              condition="abs(MPC.y1_pv - MPC.y1_sp) &lt; 0.01 and abs(MPC.y2_pv - MPC.y2_sp) &lt; 0.01 and not MPC.alarm"
              label="levels settled" x="0" y="200"/>
  <step id="Done" label="at the new levels" x="0" y="240"/>
</chart>
