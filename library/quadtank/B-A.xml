<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade B to grade A" alternatives="priority">
  <metadata><grades from="B" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>dbd72b46ace4dc4b</problem_hash><status>converged</status><cost>1.09013989</cost><max_terminal_residual>8.357652348e-10</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"A","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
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
    <ramp id="u1_1" label="u1 to 5.5565 V, then ramp to 4.8084 V in 12.5 s" tag="LC2.ff" target="4.808399482104798" duration="12.5" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.556500191386071</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.7679 V in 12.5 s" tag="LC2.ff" target="3.767871400776488" duration="12.5" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.306 V in 12.5 s" tag="LC2.ff" target="2.305979865182777" duration="12.5" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.14056 V in 12.5 s" tag="LC2.ff" target="0.14055689860361018" duration="12.5" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 0.77632 V, then ramp to 0.84782 V in 12.5 s" tag="LC1.ff" target="0.8478239897388912" duration="12.5" x="-80" y="80">
      <action qualifier="S">LC1.ff = 0.7763215318571968</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.1694 V in 12.5 s" tag="LC1.ff" target="1.1694146849959137" duration="12.5" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.2606 V in 12.5 s" tag="LC1.ff" target="2.260630177160567" duration="12.5" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 4.5915 V in 12.5 s" tag="LC1.ff" target="4.59147239861644" duration="12.5" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (53 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.094521421922257"/>
      <point t="2" value="9.180701469315917"/>
      <point t="3" value="9.258745261126233"/>
      <point t="4" value="9.328853451719429"/>
      <point t="5" value="9.391222662417379"/>
      <point t="6" value="9.44604587456423"/>
      <point t="7" value="9.493512787827688"/>
      <point t="8" value="9.533810147511662"/>
      <point t="9" value="9.567122043918452"/>
      <point t="10" value="9.593630186424804"/>
      <point t="11" value="9.613514154508367"/>
      <point t="12" value="9.626951627324432"/>
      <point t="12.5" value="9.631307985116688"/>
      <point t="13" value="9.6340216246299"/>
      <point t="14" value="9.634342299130221"/>
      <point t="15" value="9.628055105570803"/>
      <point t="16" value="9.615400385836407"/>
      <point t="17" value="9.596617623608195"/>
      <point t="18" value="9.571945447317754"/>
      <point t="19" value="9.541621590182965"/>
      <point t="20" value="9.505882807519598"/>
      <point t="21" value="9.464964751026194"/>
      <point t="22" value="9.419101801381684"/>
      <point t="23" value="9.368526860161513"/>
      <point t="24" value="9.313471104120651"/>
      <point t="25" value="9.254163703575006"/>
      <point t="26" value="9.19030249154587"/>
      <point t="27" value="9.121733316291815"/>
      <point t="28" value="9.048899302485596"/>
      <point t="29" value="8.972233167465376"/>
      <point t="30" value="8.892154912684672"/>
      <point t="31" value="8.809069673229915"/>
      <point t="32" value="8.723365807611296"/>
      <point t="33" value="8.635413284334566"/>
      <point t="34" value="8.545562411467461"/>
      <point t="35" value="8.454142929965446"/>
      <point t="36" value="8.361463472175428"/>
      <point t="37" value="8.267811366249813"/>
      <point t="37.5" value="8.220704559002412"/>
      <point t="38" value="8.173223900668056"/>
      <point t="39" value="8.076709688506682"/>
      <point t="40" value="7.978596257057239"/>
      <point t="41" value="7.879402599708948"/>
      <point t="42" value="7.77959542779343"/>
      <point t="43" value="7.679591261756003"/>
      <point t="44" value="7.57975934203863"/>
      <point t="45" value="7.4804250549459415"/>
      <point t="46" value="7.381873609513347"/>
      <point t="47" value="7.284353770767712"/>
      <point t="48" value="7.188081502106099"/>
      <point t="49" value="7.093243419856464"/>
      <point t="50" value="6.999999999146645"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (53 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.932838073355237"/>
      <point t="2" value="11.869890934463617"/>
      <point t="3" value="11.810934880314075"/>
      <point t="4" value="11.755759913136863"/>
      <point t="5" value="11.704168302964735"/>
      <point t="6" value="11.655973362903378"/>
      <point t="7" value="11.6109983992237"/>
      <point t="8" value="11.569075804541301"/>
      <point t="9" value="11.53004626957425"/>
      <point t="10" value="11.493758093489708"/>
      <point t="11" value="11.460066576657763"/>
      <point t="12" value="11.428833483669166"/>
      <point t="12.5" value="11.41409729652562"/>
      <point t="13" value="11.40000306334929"/>
      <point t="14" value="11.373896268710029"/>
      <point t="15" value="11.350439710084304"/>
      <point t="16" value="11.32948814223661"/>
      <point t="17" value="11.31090183352374"/>
      <point t="18" value="11.294546195563086"/>
      <point t="19" value="11.280291445618285"/>
      <point t="20" value="11.26801229925209"/>
      <point t="21" value="11.257587689643598"/>
      <point t="22" value="11.24890050997138"/>
      <point t="23" value="11.241837376445655"/>
      <point t="24" value="11.236288409051923"/>
      <point t="25" value="11.232147028702792"/>
      <point t="26" value="11.230250278825753"/>
      <point t="27" value="11.231402484813627"/>
      <point t="28" value="11.235453275165494"/>
      <point t="29" value="11.242255977452757"/>
      <point t="30" value="11.251667385421593"/>
      <point t="31" value="11.263547538131398"/>
      <point t="32" value="11.277759510053203"/>
      <point t="33" value="11.294169210364107"/>
      <point t="34" value="11.312645190300307"/>
      <point t="35" value="11.333058457272507"/>
      <point t="36" value="11.355282294619615"/>
      <point t="37" value="11.379192085920524"/>
      <point t="37.5" value="11.391740803548569"/>
      <point t="38" value="11.405045619870334"/>
      <point t="39" value="11.434971327993157"/>
      <point t="40" value="11.46914531670656"/>
      <point t="41" value="11.507361889669474"/>
      <point t="42" value="11.549417412446571"/>
      <point t="43" value="11.59510994327797"/>
      <point t="44" value="11.64423885074577"/>
      <point t="45" value="11.696604414006497"/>
      <point t="46" value="11.752007401667461"/>
      <point t="47" value="11.810248623268784"/>
      <point t="48" value="11.87112844791167"/>
      <point t="49" value="11.934446282376262"/>
      <point t="50" value="11.999999999630068"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 12.5 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 25 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 37.5 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 12.5 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 25 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 37.5 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_A" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
