<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade A to grade B" alternatives="priority">
  <metadata><grades from="A" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>7a75c6c87c05c0fc</problem_hash><status>converged</status><cost>1.214639667</cost><max_terminal_residual>5.855987695e-09</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:33Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"B","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_A" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 12) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change A to B: plant at grade A (x1 = 7 cm ± 0.21 cm, x2 = 12 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_A" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_A" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_A" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_A" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change A to B (50 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 0.40993 V, then ramp to 1.0241 V in 14.061 s" tag="LC2.ff" target="1.0240669390533543" duration="14.061030288081744" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.40992762052210774</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.9284 V in 12.585 s" tag="LC2.ff" target="1.9284417413966959" duration="12.58527830600791" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.174 V in 11.86 s" tag="LC2.ff" target="3.1740389609760173" duration="11.859749010952868" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.7618 V in 11.494 s" tag="LC2.ff" target="4.761819936046848" duration="11.493942394957479" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 5.5253 V, then ramp to 5.0167 V in 15.451 s" tag="LC1.ff" target="5.016664994785836" duration="15.451258363563355" x="-80" y="80">
      <action qualifier="S">LC1.ff = 5.525274143196686</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 3.9223 V in 13.514 s" tag="LC1.ff" target="3.9223402655566195" duration="13.51398514479926" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.2965 V in 11.213 s" tag="LC1.ff" target="2.2964825312157395" duration="11.212632725898946" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 0 V in 9.8221 s" tag="LC1.ff" target="1.1036159957001472e-18" duration="9.82212376573844" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (57 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.922150657596365"/>
      <point t="2" value="6.854734375509329"/>
      <point t="3" value="6.797006919333739"/>
      <point t="4" value="6.748299878583935"/>
      <point t="5" value="6.708007951570428"/>
      <point t="6" value="6.675579254080287"/>
      <point t="7" value="6.65050776835412"/>
      <point t="8" value="6.632327346341104"/>
      <point t="9" value="6.620606865485293"/>
      <point t="10" value="6.614946255103914"/>
      <point t="11" value="6.614973192133147"/>
      <point t="12" value="6.620340317680458"/>
      <point t="13" value="6.630722867678714"/>
      <point t="14" value="6.645816632990652"/>
      <point t="14.061030288081744" value="6.646883905328538"/>
      <point t="15" value="6.665751334189772"/>
      <point t="15.451258363563355" value="6.676428509029656"/>
      <point t="16" value="6.690768461937764"/>
      <point t="17" value="6.720550865236038"/>
      <point t="18" value="6.754759781360771"/>
      <point t="19" value="6.793074962699579"/>
      <point t="20" value="6.835194425105052"/>
      <point t="21" value="6.880832983839305"/>
      <point t="22" value="6.929720941321592"/>
      <point t="23" value="6.981602904465276"/>
      <point t="24" value="7.036236713997788"/>
      <point t="25" value="7.093392471026169"/>
      <point t="26" value="7.15285164875858"/>
      <point t="26.646308594089653" value="7.192408060895381"/>
      <point t="27" value="7.214475903186423"/>
      <point t="28" value="7.278871044719187"/>
      <point t="28.965243508362615" value="7.343679618980532"/>
      <point t="29" value="7.3460594567900745"/>
      <point t="30" value="7.415818456308229"/>
      <point t="31" value="7.48786280588392"/>
      <point t="32" value="7.561903065977972"/>
      <point t="33" value="7.637661271478498"/>
      <point t="34" value="7.714869894164914"/>
      <point t="35" value="7.7932708733400275"/>
      <point t="36" value="7.872614708182046"/>
      <point t="37" value="7.952659602292083"/>
      <point t="38" value="8.033170652849543"/>
      <point t="38.50605760504252" value="8.074018474304301"/>
      <point t="39" value="8.114054536728341"/>
      <point t="40" value="8.195912569528613"/>
      <point t="40.17787623426156" value="8.21057188051247"/>
      <point t="41" value="8.278633179743842"/>
      <point t="42" value="8.361865885651783"/>
      <point t="43" value="8.445223213415492"/>
      <point t="44" value="8.528321627798968"/>
      <point t="45" value="8.61077975183413"/>
      <point t="46" value="8.692216342760503"/>
      <point t="47" value="8.772248129265455"/>
      <point t="48" value="8.850487453329299"/>
      <point t="49" value="8.926539639543671"/>
      <point t="50" value="9.000000003020222"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (57 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="12.093038118172165"/>
      <point t="2" value="12.181415186854496"/>
      <point t="3" value="12.265242020833242"/>
      <point t="4" value="12.344628920962279"/>
      <point t="5" value="12.419685734619057"/>
      <point t="6" value="12.49052190702999"/>
      <point t="7" value="12.557246523604391"/>
      <point t="8" value="12.6199683433745"/>
      <point t="9" value="12.678795823620725"/>
      <point t="10" value="12.733837135746768"/>
      <point t="11" value="12.785200172466348"/>
      <point t="12" value="12.832992546369828"/>
      <point t="13" value="12.877321579958128"/>
      <point t="14" value="12.918294287255529"/>
      <point t="14.061030288081744" value="12.9206885687396"/>
      <point t="15" value="12.956022339830632"/>
      <point t="15.451258363563355" value="12.972020773866953"/>
      <point t="16" value="12.990418309539216"/>
      <point t="17" value="13.02052468945186"/>
      <point t="18" value="13.046347801260653"/>
      <point t="19" value="13.068044176073306"/>
      <point t="20" value="13.085769203802167"/>
      <point t="21" value="13.099676950038484"/>
      <point t="22" value="13.10991996432612"/>
      <point t="23" value="13.116649082396332"/>
      <point t="24" value="13.120013224995347"/>
      <point t="25" value="13.120159196041302"/>
      <point t="26" value="13.117231482848396"/>
      <point t="26.646308594089653" value="13.113770778276878"/>
      <point t="27" value="13.111372402615157"/>
      <point t="28" value="13.102739251219765"/>
      <point t="28.965243508362615" value="13.091943536997885"/>
      <point t="29" value="13.091510560207634"/>
      <point t="30" value="13.076814075313955"/>
      <point t="31" value="13.057920714045522"/>
      <point t="32" value="13.03501933300419"/>
      <point t="33" value="13.008293299643512"/>
      <point t="34" value="12.977920284653681"/>
      <point t="35" value="12.944072096823113"/>
      <point t="36" value="12.906914561301383"/>
      <point t="37" value="12.866607440221385"/>
      <point t="38" value="12.82330439428659"/>
      <point t="38.50605760504252" value="12.800296095789639"/>
      <point t="39" value="12.777153877812744"/>
      <point t="40" value="12.72831912903096"/>
      <point t="40.17787623426156" value="12.71936495358088"/>
      <point t="41" value="12.676054248637167"/>
      <point t="42" value="12.61878074395813"/>
      <point t="43" value="12.556646578232668"/>
      <point t="44" value="12.489834791690251"/>
      <point t="45" value="12.418520349894134"/>
      <point t="46" value="12.342870389418062"/>
      <point t="47" value="12.263044492219104"/>
      <point t="48" value="12.179194981663983"/>
      <point t="49" value="12.091467234446666"/>
      <point t="50" value="12.000000002460135"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 14.061030288081744" confirm="false" label="after 14.061 s (t = 14.061 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 12.58527830600791" confirm="false" label="after 12.585 s (t = 26.646 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 11.859749010952868" confirm="false" label="after 11.86 s (t = 38.506 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 11.493942394957479" confirm="false" label="after 11.494 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 15.451258363563355" confirm="false" label="after 15.451 s (t = 15.451 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 13.51398514479926" confirm="false" label="after 13.514 s (t = 28.965 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 11.212632725898946" confirm="false" label="after 11.213 s (t = 40.178 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.82212376573844" confirm="false" label="after 9.8221 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_B" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
