<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade A to grade B" alternatives="priority">
  <metadata><grades from="A" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>7a75c6c87c05c0fc</problem_hash><status>converged</status><cost>1.214639206</cost><max_terminal_residual>9.189756511e-09</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:51Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"B","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.36 cm of grade A's 3.172 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.36 cm of grade A's 6.3169 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_A" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 12) &lt;= 0.36 and abs(x3 - 3.1719599688685847) &lt;= 0.36 and abs(x4 - 6.316889874751162) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change A to B: plant at grade A (x1 = 7 cm ± 0.21 cm, x2 = 12 cm ± 0.36 cm, x3 = 3.172 cm ± 0.36 cm, x4 = 6.3169 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_A" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_A" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_A" to="Refused_x3" condition="not (abs(x3 - 3.1719599688685847) &lt;= 0.36)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.36 cm of grade A's 3.172 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_A" to="Refused_x4" condition="not (abs(x4 - 6.316889874751162) &lt;= 0.36)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.36 cm of grade A's 6.3169 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_A" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_A" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change A to B (50 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 0.40907 V, then ramp to 1.0333 V in 14.227 s" tag="LC2.ff" target="1.0332974117397025" duration="14.226547247956056" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.4090655889067787</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.9332 V in 12.458 s" tag="LC2.ff" target="1.9332243050634812" duration="12.458359686145766" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.1539 V in 11.657 s" tag="LC2.ff" target="3.1539154603131188" duration="11.656731060648244" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.7608 V in 11.658 s" tag="LC2.ff" target="4.760834194296315" duration="11.658362005249934" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 5.5268 V, then ramp to 5.0067 V in 15.647 s" tag="LC1.ff" target="5.006698327882241" duration="15.647426221611326" x="-80" y="80">
      <action qualifier="S">LC1.ff = 5.526772329058332</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 3.905 V in 13.457 s" tag="LC1.ff" target="3.905019371803557" duration="13.457170891545314" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.3024 V in 11.041 s" tag="LC1.ff" target="2.3023595063083153" duration="11.041131608445358" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 0 V in 9.8543 s" tag="LC1.ff" target="4.5459265662403236e-18" duration="9.854271278398002" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (57 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.922127053206691"/>
      <point t="2" value="6.854697074972335"/>
      <point t="3" value="6.796964639987434"/>
      <point t="4" value="6.7482602959614635"/>
      <point t="5" value="6.707977816987405"/>
      <point t="6" value="6.675564489646904"/>
      <point t="7" value="6.650513545327648"/>
      <point t="8" value="6.632358150880416"/>
      <point t="9" value="6.620666554649509"/>
      <point t="10" value="6.615038105140891"/>
      <point t="11" value="6.615099940560615"/>
      <point t="12" value="6.620504200286442"/>
      <point t="13" value="6.63092565128463"/>
      <point t="14" value="6.646059644668978"/>
      <point t="14.226547247956056" value="6.650113119617973"/>
      <point t="15" value="6.665904103864773"/>
      <point t="15.647426221611326" value="6.681471284452676"/>
      <point t="16" value="6.690819645197858"/>
      <point t="17" value="6.720523486405005"/>
      <point t="18" value="6.754677003054332"/>
      <point t="19" value="6.792957501021874"/>
      <point t="20" value="6.835060712743351"/>
      <point t="21" value="6.88069931547748"/>
      <point t="22" value="6.92960160311271"/>
      <point t="23" value="6.98151028969135"/>
      <point t="24" value="7.0361814265997555"/>
      <point t="25" value="7.093383418397915"/>
      <point t="26" value="7.152896124969954"/>
      <point t="26.68490693410182" value="7.194881479409004"/>
      <point t="27" value="7.214564174298295"/>
      <point t="28" value="7.278962018843804"/>
      <point t="29" value="7.346134529718402"/>
      <point t="29.10459711315664" value="7.353312545937485"/>
      <point t="30" value="7.4158653412358175"/>
      <point t="31" value="7.487876955925173"/>
      <point t="32" value="7.561879661121242"/>
      <point t="33" value="7.637595221518687"/>
      <point t="34" value="7.714755859956272"/>
      <point t="35" value="7.793103285341674"/>
      <point t="36" value="7.87238778261841"/>
      <point t="37" value="7.952367355270686"/>
      <point t="38" value="8.032806912593657"/>
      <point t="38.341637994750066" value="8.060352416805282"/>
      <point t="39" value="8.113717890687218"/>
      <point t="40" value="8.195670929455103"/>
      <point t="40.145728721602" value="8.207691876485839"/>
      <point t="41" value="8.278474712160591"/>
      <point t="42" value="8.361775973675234"/>
      <point t="43" value="8.445187791750909"/>
      <point t="44" value="8.528327226454767"/>
      <point t="45" value="8.610813475571714"/>
      <point t="46" value="8.692265853559277"/>
      <point t="47" value="8.77230163206324"/>
      <point t="48" value="8.850533685019201"/>
      <point t="49" value="8.926567861384001"/>
      <point t="50" value="8.999999997297095"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (57 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="12.093078721240445"/>
      <point t="2" value="12.181485406327944"/>
      <point t="3" value="12.265331210036141"/>
      <point t="4" value="12.344726773512518"/>
      <point t="5" value="12.419782284770823"/>
      <point t="6" value="12.490607529990559"/>
      <point t="7" value="12.557311935762872"/>
      <point t="8" value="12.620004602380806"/>
      <point t="9" value="12.678794328253623"/>
      <point t="10" value="12.73378962551062"/>
      <point t="11" value="12.785098726857534"/>
      <point t="12" value="12.832829583755464"/>
      <point t="13" value="12.877089856012127"/>
      <point t="14" value="12.91798689290003"/>
      <point t="14.226547247956056" value="12.926795773131955"/>
      <point t="15" value="12.955630518082533"/>
      <point t="15.647426221611326" value="12.978328473850306"/>
      <point t="16" value="12.990059739072265"/>
      <point t="17" value="13.0203312415013"/>
      <point t="18" value="13.04628827629582"/>
      <point t="19" value="13.068088214311754"/>
      <point t="20" value="13.085887281049269"/>
      <point t="21" value="13.099840371980873"/>
      <point t="22" value="13.11010085910456"/>
      <point t="23" value="13.116820391389938"/>
      <point t="24" value="13.12014869176778"/>
      <point t="25" value="13.120233353446242"/>
      <point t="26" value="13.117219638321732"/>
      <point t="26.68490693410182" value="13.113441569816448"/>
      <point t="27" value="13.11125051671115"/>
      <point t="28" value="13.102482401985219"/>
      <point t="29" value="13.091094502125264"/>
      <point t="29.10459711315664" value="13.089759244301764"/>
      <point t="30" value="13.076484095955296"/>
      <point t="31" value="13.057681291598803"/>
      <point t="32" value="13.0348639121907"/>
      <point t="33" value="13.008214990652592"/>
      <point t="34" value="12.977911881326161"/>
      <point t="35" value="12.944126096167162"/>
      <point t="36" value="12.907023183998165"/>
      <point t="37" value="12.866762651873469"/>
      <point t="38" value="12.823497927057787"/>
      <point t="38.341637994750066" value="12.808055097157196"/>
      <point t="39" value="12.777378474884136"/>
      <point t="40" value="12.728572634020757"/>
      <point t="40.145728721602" value="12.721246630116116"/>
      <point t="41" value="12.67626477443527"/>
      <point t="42" value="12.618942130073771"/>
      <point t="43" value="12.556766453225505"/>
      <point t="44" value="12.489920233969087"/>
      <point t="45" value="12.418577913733204"/>
      <point t="46" value="12.342906131525053"/>
      <point t="47" value="12.263063998427224"/>
      <point t="48" value="12.17920339347691"/>
      <point t="49" value="12.091469275156337"/>
      <point t="50" value="12.000000002607289"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 14.226547247956056" confirm="false" label="after 14.227 s (t = 14.227 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 12.458359686145766" confirm="false" label="after 12.458 s (t = 26.685 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 11.656731060648244" confirm="false" label="after 11.657 s (t = 38.342 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 11.658362005249934" confirm="false" label="after 11.658 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 15.647426221611326" confirm="false" label="after 15.647 s (t = 15.647 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 13.457170891545314" confirm="false" label="after 13.457 s (t = 29.105 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 11.041131608445358" confirm="false" label="after 11.041 s (t = 40.146 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.854271278398002" confirm="false" label="after 9.8543 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_B" final="true" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
