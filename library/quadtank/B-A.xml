<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade B to grade A" alternatives="priority">
  <metadata><grades from="B" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>f98f8686f33baace</problem_hash><status>converged</status><cost>1.089977449</cost><max_terminal_residual>4.122029829e-09</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:52Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"A","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_B" initial="true" label="Grade B in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.36 cm of grade B's 4.906 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.36 cm of grade B's 5.2061 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_B" to="Change" condition="abs(x1 - 9) &lt;= 0.27 and abs(x2 - 12) &lt;= 0.36 and abs(x3 - 4.906022792362697) &lt;= 0.36 and abs(x4 - 5.206074452539352) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change B to A: plant at grade B (x1 = 9 cm ± 0.27 cm, x2 = 12 cm ± 0.36 cm, x3 = 4.906 cm ± 0.36 cm, x4 = 5.2061 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_B" to="Refused_x1" condition="not (abs(x1 - 9) &lt;= 0.27)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_B" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_B" to="Refused_x3" condition="not (abs(x3 - 4.906022792362697) &lt;= 0.36)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.36 cm of grade B's 4.906 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_B" to="Refused_x4" condition="not (abs(x4 - 5.206074452539352) &lt;= 0.36)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.36 cm of grade B's 5.2061 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_B" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_B" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change B to A (50 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 5.5715 V, then ramp to 4.5654 V in 15.945 s" tag="LC2.ff" target="4.5654367746932" duration="15.9450988491936" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.571454248698322</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.3118 V in 13.436 s" tag="LC2.ff" target="3.3118180775229455" duration="13.43645882235682" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 1.8184 V in 11.276 s" tag="LC2.ff" target="1.8184177024038628" duration="11.27637377970915" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.10198 V in 9.3421 s" tag="LC2.ff" target="0.10197927689734473" duration="9.342068548740428" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 0.75073 V, then ramp to 0.9551 V in 19.095 s" tag="LC1.ff" target="0.9551027018536777" duration="19.095127455261185" x="-80" y="80">
      <action qualifier="S">LC1.ff = 0.7507319823893608</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.5571 V in 11.592 s" tag="LC1.ff" target="1.557098662347558" duration="11.592489188267805" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.6953 V in 9.4642 s" tag="LC1.ff" target="2.6952768829779714" duration="9.464221408703665" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 4.627 V in 9.8482 s" tag="LC1.ff" target="4.627024428997771" duration="9.848161947767345" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (57 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.094940725345845"/>
      <point t="2" value="9.181381200962045"/>
      <point t="3" value="9.259539651652402"/>
      <point t="4" value="9.329629902060782"/>
      <point t="5" value="9.39186182381598"/>
      <point t="6" value="9.446441740922522"/>
      <point t="7" value="9.49357279712138"/>
      <point t="8" value="9.533455289063422"/>
      <point t="9" value="9.566286968241966"/>
      <point t="10" value="9.592263314273485"/>
      <point t="11" value="9.611577781637484"/>
      <point t="12" value="9.624422021280619"/>
      <point t="13" value="9.630986078502612"/>
      <point t="14" value="9.631458567989306"/>
      <point t="15" value="9.626026826706024"/>
      <point t="15.9450988491936" value="9.615634408137387"/>
      <point t="16" value="9.614875513651636"/>
      <point t="17" value="9.597632508989285"/>
      <point t="18" value="9.574043804330882"/>
      <point t="19" value="9.544310720483121"/>
      <point t="19.095127455261185" value="9.541169530789611"/>
      <point t="20" value="9.508649078110595"/>
      <point t="21" value="9.46735666258578"/>
      <point t="22" value="9.420757727266217"/>
      <point t="23" value="9.369174883356255"/>
      <point t="24" value="9.31292830306548"/>
      <point t="25" value="9.252334862847768"/>
      <point t="26" value="9.187707227846692"/>
      <point t="27" value="9.119352897854043"/>
      <point t="28" value="9.047573238210052"/>
      <point t="29" value="8.972662520382633"/>
      <point t="29.38155767155042" value="8.94331467545041"/>
      <point t="30" value="8.89465617672992"/>
      <point t="30.68761664352899" value="8.838821147026987"/>
      <point t="31" value="8.812878286763496"/>
      <point t="32" value="8.727611448794079"/>
      <point t="33" value="8.63935681933362"/>
      <point t="34" value="8.548603005428076"/>
      <point t="35" value="8.455810241001254"/>
      <point t="36" value="8.361408578327788"/>
      <point t="37" value="8.265796830996756"/>
      <point t="38" value="8.169342225787968"/>
      <point t="39" value="8.0723806840439"/>
      <point t="40" value="7.975217629403265"/>
      <point t="40.151838052232655" value="7.960464656981655"/>
      <point t="40.65793145125957" value="7.911321062744793"/>
      <point t="41" value="7.878053483371971"/>
      <point t="42" value="7.78007490862715"/>
      <point t="43" value="7.68137753213713"/>
      <point t="44" value="7.582380762539038"/>
      <point t="45" value="7.483455765717321"/>
      <point t="46" value="7.384929188915653"/>
      <point t="47" value="7.287087075945093"/>
      <point t="48" value="7.19017877915336"/>
      <point t="49" value="7.094420733321027"/>
      <point t="50" value="7.000000001705448"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (57 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.932137887499582"/>
      <point t="2" value="11.868664401498332"/>
      <point t="3" value="11.809349620197969"/>
      <point t="4" value="11.753977680307358"/>
      <point t="5" value="11.702345292576656"/>
      <point t="6" value="11.654260478609771"/>
      <point t="7" value="11.609541489414125"/>
      <point t="8" value="11.568015872169543"/>
      <point t="9" value="11.529519659843452"/>
      <point t="10" value="11.493896662714972"/>
      <point t="11" value="11.460997845028468"/>
      <point t="12" value="11.430680774131305"/>
      <point t="13" value="11.402809130835866"/>
      <point t="14" value="11.377252272166468"/>
      <point t="15" value="11.353884839122374"/>
      <point t="15.9450988491936" value="11.333704002783442"/>
      <point t="16" value="11.332586402658407"/>
      <point t="17" value="11.31323538772374"/>
      <point t="18" value="11.295695455322084"/>
      <point t="19" value="11.27983129905623"/>
      <point t="19.095127455261185" value="11.278404688398302"/>
      <point t="20" value="11.266031266874348"/>
      <point t="21" value="11.254903187064647"/>
      <point t="22" value="11.246316547775695"/>
      <point t="23" value="11.240139241480879"/>
      <point t="24" value="11.236243072530165"/>
      <point t="25" value="11.234503526566549"/>
      <point t="26" value="11.234799556267829"/>
      <point t="27" value="11.237013381421084"/>
      <point t="28" value="11.241030301658759"/>
      <point t="29" value="11.246738520523007"/>
      <point t="29.38155767155042" value="11.249339409941935"/>
      <point t="30" value="11.254027524712349"/>
      <point t="30.68761664352899" value="11.259890969176237"/>
      <point t="31" value="11.26287199092819"/>
      <point t="32" value="11.274629735052129"/>
      <point t="33" value="11.289638780532318"/>
      <point t="34" value="11.307740695318758"/>
      <point t="35" value="11.328779961147708"/>
      <point t="36" value="11.352603750533866"/>
      <point t="37" value="11.379061708613385"/>
      <point t="38" value="11.408005738392323"/>
      <point t="39" value="11.439289788016653"/>
      <point t="40" value="11.472769638701303"/>
      <point t="40.151838052232655" value="11.478036204932454"/>
      <point t="40.65793145125957" value="11.49622490163153"/>
      <point t="41" value="11.50914155314068"/>
      <point t="42" value="11.549696828866582"/>
      <point t="43" value="11.594248193049886"/>
      <point t="44" value="11.642580506677911"/>
      <point t="45" value="11.694479705452371"/>
      <point t="46" value="11.749732330161892"/>
      <point t="47" value="11.808125027156873"/>
      <point t="48" value="11.869444011863266"/>
      <point t="49" value="11.933474486356097"/>
      <point t="50" value="12.000000001143725"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 15.9450988491936" confirm="false" label="after 15.945 s (t = 15.945 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 13.43645882235682" confirm="false" label="after 13.436 s (t = 29.382 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 11.27637377970915" confirm="false" label="after 11.276 s (t = 40.658 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 9.342068548740428" confirm="false" label="after 9.3421 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 19.095127455261185" confirm="false" label="after 19.095 s (t = 19.095 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 11.592489188267805" confirm="false" label="after 11.592 s (t = 30.688 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 9.464221408703665" confirm="false" label="after 9.4642 s (t = 40.152 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.848161947767345" confirm="false" label="after 9.8482 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_A" final="true" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
