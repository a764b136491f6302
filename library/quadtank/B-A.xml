<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade B to grade A" alternatives="priority">
  <metadata><grades from="B" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>f98f8686f33baace</problem_hash><status>converged</status><cost>1.089977448</cost><max_terminal_residual>5.452621465e-09</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:36Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"A","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_B" initial="true" label="Grade B in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_B" to="Change" condition="abs(x1 - 9) &lt;= 0.27 and abs(x2 - 12) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change B to A: plant at grade B (x1 = 9 cm ± 0.27 cm, x2 = 12 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_B" to="Refused_x1" condition="not (abs(x1 - 9) &lt;= 0.27)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_B" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_B" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_B" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change B to A (50 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 5.5715 V, then ramp to 4.5654 V in 15.945 s" tag="LC2.ff" target="4.565436349531158" duration="15.94510462709364" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.5714542825931135</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.3118 V in 13.436 s" tag="LC2.ff" target="3.3118175283246187" duration="13.436457767933687" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 1.8184 V in 11.276 s" tag="LC2.ff" target="1.818417712641863" duration="11.276368697444628" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.10198 V in 9.3421 s" tag="LC2.ff" target="0.10197932629762736" duration="9.342068907528045" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 0.75073 V, then ramp to 0.9551 V in 19.095 s" tag="LC1.ff" target="0.9551028200321081" duration="19.095131925322907" x="-80" y="80">
      <action qualifier="S">LC1.ff = 0.7507319547631734</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.5571 V in 11.592 s" tag="LC1.ff" target="1.5570989433357336" duration="11.592488346119143" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.6953 V in 9.4642 s" tag="LC1.ff" target="2.695277577765098" duration="9.464222163250085" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 4.627 V in 9.8482 s" tag="LC1.ff" target="4.62702452868381" duration="9.848157565307865" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (57 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.094940726349556"/>
      <point t="2" value="9.181381202706463"/>
      <point t="3" value="9.259539653889895"/>
      <point t="4" value="9.329629904559088"/>
      <point t="5" value="9.391861826358223"/>
      <point t="6" value="9.446441743307265"/>
      <point t="7" value="9.493572799162669"/>
      <point t="8" value="9.53345529059086"/>
      <point t="9" value="9.566286969100796"/>
      <point t="10" value="9.592263314324644"/>
      <point t="11" value="9.611577780757694"/>
      <point t="12" value="9.624422019362436"/>
      <point t="13" value="9.630986075454482"/>
      <point t="14" value="9.6314585637356"/>
      <point t="15" value="9.626026821187052"/>
      <point t="15.94510462709364" value="9.615634322554325"/>
      <point t="16" value="9.614875507145289"/>
      <point t="17" value="9.597632506762071"/>
      <point t="18" value="9.574043805915451"/>
      <point t="19" value="9.544310725435698"/>
      <point t="19.095131925322907" value="9.54116938717393"/>
      <point t="20" value="9.508649085786063"/>
      <point t="21" value="9.467356672069227"/>
      <point t="22" value="9.42075773771127"/>
      <point t="23" value="9.369174893988372"/>
      <point t="24" value="9.312928313182297"/>
      <point t="25" value="9.252334871818992"/>
      <point t="26" value="9.187707235113502"/>
      <point t="27" value="9.119352902927965"/>
      <point t="28" value="9.047573240671312"/>
      <point t="29" value="8.972662519877979"/>
      <point t="29.381562395027327" value="8.943314307925455"/>
      <point t="30" value="8.894656176835404"/>
      <point t="30.68762027144205" value="8.838820849854676"/>
      <point t="31" value="8.812878289672879"/>
      <point t="32" value="8.727611453796694"/>
      <point t="33" value="8.639356825658716"/>
      <point t="34" value="8.548603012454297"/>
      <point t="35" value="8.45581024824979"/>
      <point t="36" value="8.361408585453571"/>
      <point t="37" value="8.265796837778264"/>
      <point t="38" value="8.169342232116106"/>
      <point t="39" value="8.072380689910444"/>
      <point t="40" value="7.9752176348893595"/>
      <point t="40.151842434692135" value="7.960464236645552"/>
      <point t="40.657931092471955" value="7.911321102737159"/>
      <point t="41" value="7.878053488078646"/>
      <point t="42" value="7.780074911915724"/>
      <point t="43" value="7.681377534043539"/>
      <point t="44" value="7.582380763209216"/>
      <point t="45" value="7.483455765395251"/>
      <point t="46" value="7.384929187931457"/>
      <point t="47" value="7.287087074703547"/>
      <point t="48" value="7.190178778123139"/>
      <point t="49" value="7.094420733024818"/>
      <point t="50" value="7.0000000027110065"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (57 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.93213788674963"/>
      <point t="2" value="11.868664400195563"/>
      <point t="3" value="11.80934961852911"/>
      <point t="4" value="11.753977678449438"/>
      <point t="5" value="11.70234529069762"/>
      <point t="6" value="11.654260476868984"/>
      <point t="7" value="11.60954148796283"/>
      <point t="8" value="11.568015871151262"/>
      <point t="9" value="11.529519659394348"/>
      <point t="10" value="11.493896662964152"/>
      <point t="11" value="11.460997846098275"/>
      <point t="12" value="11.43068077613758"/>
      <point t="13" value="11.402809133888166"/>
      <point t="14" value="11.377252276368292"/>
      <point t="15" value="11.35388484457134"/>
      <point t="15.94510462709364" value="11.333703891567058"/>
      <point t="16" value="11.332586409446698"/>
      <point t="17" value="11.313235396029674"/>
      <point t="18" value="11.295695465381224"/>
      <point t="19" value="11.279831311083058"/>
      <point t="19.095131925322907" value="11.278404633912753"/>
      <point t="20" value="11.26603127610666"/>
      <point t="21" value="11.254903193587895"/>
      <point t="22" value="11.246316552194271"/>
      <point t="23" value="11.24013924437602"/>
      <point t="24" value="11.236243074460603"/>
      <point t="25" value="11.234503528069098"/>
      <point t="26" value="11.234799557857926"/>
      <point t="27" value="11.237013383593288"/>
      <point t="28" value="11.241030304887195"/>
      <point t="29" value="11.246738525261787"/>
      <point t="29.381562395027327" value="11.249339448971208"/>
      <point t="30" value="11.25402753142947"/>
      <point t="30.68762027144205" value="11.259891010256553"/>
      <point t="31" value="11.262871997842517"/>
      <point t="32" value="11.27462973793038"/>
      <point t="33" value="11.289638780515688"/>
      <point t="34" value="11.30774069352511"/>
      <point t="35" value="11.328779958672015"/>
      <point t="36" value="11.35260374844861"/>
      <point t="37" value="11.379061707968928"/>
      <point t="38" value="11.408005740217263"/>
      <point t="39" value="11.439289793318137"/>
      <point t="40" value="11.47276964846532"/>
      <point t="40.151842434692135" value="11.478036368144751"/>
      <point t="40.657931092471955" value="11.496224896367716"/>
      <point t="41" value="11.509141559592987"/>
      <point t="42" value="11.549696831285072"/>
      <point t="43" value="11.594248192265281"/>
      <point t="44" value="11.64258050352225"/>
      <point t="45" value="11.694479700759056"/>
      <point t="46" value="11.749732324765823"/>
      <point t="47" value="11.808125021894645"/>
      <point t="48" value="11.869444007573438"/>
      <point t="49" value="11.933474483879511"/>
      <point t="50" value="12.00000000132392"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 15.94510462709364" confirm="false" label="after 15.945 s (t = 15.945 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 13.436457767933687" confirm="false" label="after 13.436 s (t = 29.382 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 11.276368697444628" confirm="false" label="after 11.276 s (t = 40.658 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 9.342068907528045" confirm="false" label="after 9.3421 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 19.095131925322907" confirm="false" label="after 19.095 s (t = 19.095 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 11.592488346119143" confirm="false" label="after 11.592 s (t = 30.688 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 9.464222163250085" confirm="false" label="after 9.4642 s (t = 40.152 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.848157565307865" confirm="false" label="after 9.8482 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_A" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
