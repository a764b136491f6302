<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade A to grade C" alternatives="priority">
  <metadata><grades from="A" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>4bcd00153d474fdd</problem_hash><status>converged</status><cost>1.078558448</cost><max_terminal_residual>7.41694528e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:52Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"C","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.36 cm of grade A's 3.172 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.36 cm of grade A's 6.3169 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_A" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 12) &lt;= 0.36 and abs(x3 - 3.1719599688685847) &lt;= 0.36 and abs(x4 - 6.316889874751162) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change A to C: plant at grade A (x1 = 7 cm ± 0.21 cm, x2 = 12 cm ± 0.36 cm, x3 = 3.172 cm ± 0.36 cm, x4 = 6.3169 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_A" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_A" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_A" to="Refused_x3" condition="not (abs(x3 - 3.1719599688685847) &lt;= 0.36)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.36 cm of grade A's 3.172 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_A" to="Refused_x4" condition="not (abs(x4 - 6.316889874751162) &lt;= 0.36)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.36 cm of grade A's 6.3169 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_A" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_A" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change A to C (70 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 6.0532 V, then ramp to 5.1375 V in 22.618 s" tag="LC2.ff" target="5.137505423083195" duration="22.618261949119624" x="-240" y="80">
      <action qualifier="S">LC2.ff = 6.053187921174028</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.8388 V in 19.08 s" tag="LC2.ff" target="3.838769854966195" duration="19.07998697563831" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.1983 V in 15.728 s" tag="LC2.ff" target="2.198334070857149" duration="15.728376463633204" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.26444 V in 12.573 s" tag="LC2.ff" target="0.26443833489121316" duration="12.573374611608862" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3305 V, then ramp to 2.1235 V in 36.143 s" tag="LC1.ff" target="2.1234774900801447" duration="36.143332313362976" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.3304840332873096</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.1363 V in 14.921 s" tag="LC1.ff" target="2.1362523089240426" duration="14.921240600506273" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.2861 V in 10.508 s" tag="LC1.ff" target="2.286087647323081" duration="10.508198337249965" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.5758 V in 8.4272 s" tag="LC1.ff" target="2.5758435654494725" duration="8.427228748880786" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (77 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="7.104591321171967"/>
      <point t="2" value="7.205386669522856"/>
      <point t="3" value="7.302473130999588"/>
      <point t="4" value="7.395934292495879"/>
      <point t="5" value="7.48585048217212"/>
      <point t="6" value="7.572298988264901"/>
      <point t="7" value="7.655354258115813"/>
      <point t="8" value="7.735088079658841"/>
      <point t="9" value="7.811569747296013"/>
      <point t="10" value="7.884866213872616"/>
      <point t="11" value="7.95504223010705"/>
      <point t="12" value="8.022160472925039"/>
      <point t="13" value="8.086281663639893"/>
      <point t="14" value="8.147464677048287"/>
      <point t="15" value="8.205766642306159"/>
      <point t="16" value="8.26124303634788"/>
      <point t="17" value="8.313947770552186"/>
      <point t="18" value="8.363933271245466"/>
      <point t="19" value="8.411250554545171"/>
      <point t="20" value="8.455949296197268"/>
      <point t="21" value="8.498077896685015"/>
      <point t="22" value="8.53768354186091"/>
      <point t="22.618261949119624" value="8.560928227013248"/>
      <point t="23" value="8.57474480864729"/>
      <point t="24" value="8.608630872671194"/>
      <point t="25" value="8.639224960983105"/>
      <point t="26" value="8.666586943137629"/>
      <point t="27" value="8.690775336222455"/>
      <point t="28" value="8.711847371394972"/>
      <point t="29" value="8.729859055861432"/>
      <point t="30" value="8.74486523146451"/>
      <point t="31" value="8.756919629609605"/>
      <point t="32" value="8.766074922845005"/>
      <point t="33" value="8.772382773480869"/>
      <point t="34" value="8.775893879364803"/>
      <point t="35" value="8.776658017146062"/>
      <point t="36" value="8.774724083027275"/>
      <point t="36.143332313362976" value="8.774228635911154"/>
      <point t="37" value="8.770142023818142"/>
      <point t="38" value="8.762972464788843"/>
      <point t="39" value="8.753279010083457"/>
      <point t="40" value="8.741123741210501"/>
      <point t="41" value="8.726567260869684"/>
      <point t="41.698248924757934" value="8.71501114726528"/>
      <point t="42" value="8.709613358105434"/>
      <point t="43" value="8.68946174026567"/>
      <point t="44" value="8.665893321526084"/>
      <point t="45" value="8.638985845357157"/>
      <point t="46" value="8.608815502447062"/>
      <point t="47" value="8.575456997467787"/>
      <point t="48" value="8.53898361174768"/>
      <point t="49" value="8.499467264258485"/>
      <point t="50" value="8.456978569870708"/>
      <point t="51" value="8.41158689531015"/>
      <point t="51.06457291386925" value="8.408557662429905"/>
      <point t="52" value="8.363365551691889"/>
      <point t="53" value="8.312411101332703"/>
      <point t="54" value="8.258824887836987"/>
      <point t="55" value="8.20270535717243"/>
      <point t="56" value="8.14414813511664"/>
      <point t="57" value="8.083246104831659"/>
      <point t="57.42662538839114" value="8.056572486835893"/>
      <point t="58" value="8.019816714640006"/>
      <point t="59" value="7.952725527650863"/>
      <point t="60" value="7.881938360111266"/>
      <point t="61" value="7.80757041095386"/>
      <point t="61.572771251119214" value="7.76340536341921"/>
      <point t="62" value="7.729735105194765"/>
      <point t="63" value="7.64856768078271"/>
      <point t="64" value="7.5642285153848015"/>
      <point t="65" value="7.476874331349503"/>
      <point t="66" value="7.386656533465676"/>
      <point t="67" value="7.293721362113802"/>
      <point t="68" value="7.198210055813256"/>
      <point t="69" value="7.100259020232941"/>
      <point t="70" value="7.000000002414097"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (77 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.998471014176781"/>
      <point t="2" value="12.000028428376684"/>
      <point t="3" value="12.004496449739506"/>
      <point t="4" value="12.011709619658529"/>
      <point t="5" value="12.0215118632598"/>
      <point t="6" value="12.033755660324728"/>
      <point t="7" value="12.048301319767138"/>
      <point t="8" value="12.065016341479156"/>
      <point t="9" value="12.083774851682724"/>
      <point t="10" value="12.104457100804453"/>
      <point t="11" value="12.126949015305902"/>
      <point t="12" value="12.151141795219699"/>
      <point t="13" value="12.176931551983502"/>
      <point t="14" value="12.204218981047664"/>
      <point t="15" value="12.232909064893807"/>
      <point t="16" value="12.262910802800528"/>
      <point t="17" value="12.29413696412079"/>
      <point t="18" value="12.326503862452201"/>
      <point t="19" value="12.359931148677642"/>
      <point t="20" value="12.394341619833938"/>
      <point t="21" value="12.429661043075644"/>
      <point t="22" value="12.465817994017762"/>
      <point t="22.618261949119624" value="12.488561308022092"/>
      <point t="23" value="12.502743485718177"/>
      <point t="24" value="12.540361609938154"/>
      <point t="25" value="12.57858645679979"/>
      <point t="26" value="12.617334287678421"/>
      <point t="27" value="12.65652429938152"/>
      <point t="28" value="12.696078460339352"/>
      <point t="29" value="12.735921359200976"/>
      <point t="30" value="12.775980062713828"/>
      <point t="31" value="12.816183983330133"/>
      <point t="32" value="12.856464755630785"/>
      <point t="33" value="12.896756120455517"/>
      <point t="34" value="12.936993816367071"/>
      <point t="35" value="12.977115477496541"/>
      <point t="36" value="13.017060537772657"/>
      <point t="36.143332313362976" value="13.022768019070813"/>
      <point t="37" value="13.056844420004534"/>
      <point t="38" value="13.096534698721516"/>
      <point t="39" value="13.136075597910803"/>
      <point t="40" value="13.17541075484027"/>
      <point t="41" value="13.214485233960358"/>
      <point t="41.698248924757934" value="13.24158576716835"/>
      <point t="42" value="13.253245321220485"/>
      <point t="43" value="13.291628274316292"/>
      <point t="44" value="13.32955548758801"/>
      <point t="45" value="13.366948444537963"/>
      <point t="46" value="13.403730298199186"/>
      <point t="47" value="13.439825760808189"/>
      <point t="48" value="13.475161000217422"/>
      <point t="49" value="13.50966353877522"/>
      <point t="50" value="13.543262156248037"/>
      <point t="51" value="13.575886795932268"/>
      <point t="51.06457291386925" value="13.577958349728208"/>
      <point t="52" value="13.607648735415962"/>
      <point t="53" value="13.638708134008334"/>
      <point t="54" value="13.668994413301135"/>
      <point t="55" value="13.698437005325868"/>
      <point t="56" value="13.726966127442514"/>
      <point t="57" value="13.754512698985051"/>
      <point t="57.42662538839114" value="13.765948886351364"/>
      <point t="58" value="13.781006931470927"/>
      <point t="59" value="13.806357534897023"/>
      <point t="60" value="13.830455638907477"/>
      <point t="61" value="13.85319236778588"/>
      <point t="61.572771251119214" value="13.865560191120418"/>
      <point t="62" value="13.874515750292508"/>
      <point t="63" value="13.894776725035266"/>
      <point t="64" value="13.913962355747094"/>
      <point t="65" value="13.931957478078706"/>
      <point t="66" value="13.948646490090313"/>
      <point t="67" value="13.963913109894605"/>
      <point t="68" value="13.977640115711925"/>
      <point t="69" value="13.989709067575328"/>
      <point t="70" value="14.000000006900637"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 70 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 22.618261949119624" confirm="false" label="after 22.618 s (t = 22.618 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 19.07998697563831" confirm="false" label="after 19.08 s (t = 41.698 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 15.728376463633204" confirm="false" label="after 15.728 s (t = 57.427 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 12.573374611608862" confirm="false" label="after 12.573 s (t = 70 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 36.143332313362976" confirm="false" label="after 36.143 s (t = 36.143 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 14.921240600506273" confirm="false" label="after 14.921 s (t = 51.065 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 10.508198337249965" confirm="false" label="after 10.508 s (t = 61.573 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 8.427228748880786" confirm="false" label="after 8.4272 s (t = 70 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 70" confirm="false" label="after 70 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 70" confirm="false" label="after 70 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" final="true" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
