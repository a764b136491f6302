<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade A to grade C" alternatives="priority">
  <metadata><grades from="A" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>4bcd00153d474fdd</problem_hash><status>converged</status><cost>1.078558448</cost><max_terminal_residual>7.268520008e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:34Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"C","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_A" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 12) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change A to C: plant at grade A (x1 = 7 cm ± 0.21 cm, x2 = 12 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_A" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_A" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_A" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_A" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change A to C (70 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 6.0532 V, then ramp to 5.1375 V in 22.618 s" tag="LC2.ff" target="5.1375051313325075" duration="22.618267744540653" x="-240" y="80">
      <action qualifier="S">LC2.ff = 6.053187954368339</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.8388 V in 19.08 s" tag="LC2.ff" target="3.838769790387239" duration="19.079981161751874" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.1983 V in 15.728 s" tag="LC2.ff" target="2.198334870927692" duration="15.728369933624641" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.26444 V in 12.573 s" tag="LC2.ff" target="0.26443846680937694" duration="12.573381160082832" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3305 V, then ramp to 2.1235 V in 36.143 s" tag="LC1.ff" target="2.1234775687988967" duration="36.14331481729988" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.330484043014258</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.1363 V in 14.921 s" tag="LC1.ff" target="2.136252194109567" duration="14.921240438852628" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.2861 V in 10.508 s" tag="LC1.ff" target="2.2860873794833636" duration="10.508205690750273" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.5758 V in 8.4272 s" tag="LC1.ff" target="2.5758435199143297" duration="8.427239053097217" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (77 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="7.104591322222399"/>
      <point t="2" value="7.205386671491042"/>
      <point t="3" value="7.302473133753101"/>
      <point t="4" value="7.39593429590249"/>
      <point t="5" value="7.485850486099792"/>
      <point t="6" value="7.572298992581805"/>
      <point t="7" value="7.655354262690333"/>
      <point t="8" value="7.73508808435959"/>
      <point t="9" value="7.811569751991851"/>
      <point t="10" value="7.8848662184326725"/>
      <point t="11" value="7.955042234400741"/>
      <point t="12" value="8.022160476822096"/>
      <point t="13" value="8.086281667010379"/>
      <point t="14" value="8.147464679762635"/>
      <point t="15" value="8.20576664423519"/>
      <point t="16" value="8.261243037362835"/>
      <point t="17" value="8.31394777052475"/>
      <point t="18" value="8.363933270047797"/>
      <point t="19" value="8.411250552049934"/>
      <point t="20" value="8.45594929227766"/>
      <point t="21" value="8.498077891214793"/>
      <point t="22" value="8.537683534714425"/>
      <point t="22.618267744540653" value="8.560928432253199"/>
      <point t="23" value="8.574744801733205"/>
      <point t="24" value="8.60863086897729"/>
      <point t="25" value="8.639224960127072"/>
      <point t="26" value="8.666586944743063"/>
      <point t="27" value="8.690775339918735"/>
      <point t="28" value="8.711847376817136"/>
      <point t="29" value="8.729859062650053"/>
      <point t="30" value="8.744865239265597"/>
      <point t="31" value="8.756919638074491"/>
      <point t="32" value="8.766074931630278"/>
      <point t="33" value="8.772382782248277"/>
      <point t="34" value="8.775893887781182"/>
      <point t="35" value="8.77665802488327"/>
      <point t="36" value="8.77472408976213"/>
      <point t="36.14331481729988" value="8.774228706270225"/>
      <point t="37" value="8.770142029344445"/>
      <point t="38" value="8.762972469068169"/>
      <point t="39" value="8.753279013039318"/>
      <point t="40" value="8.741123742726923"/>
      <point t="41" value="8.726567260793077"/>
      <point t="41.69824890629253" value="8.715011146286622"/>
      <point t="42" value="8.709613356270946"/>
      <point t="43" value="8.689461736951465"/>
      <point t="44" value="8.665893317149767"/>
      <point t="45" value="8.638985840292921"/>
      <point t="46" value="8.608815497027514"/>
      <point t="47" value="8.575456991985723"/>
      <point t="48" value="8.538983606457808"/>
      <point t="49" value="8.499467259379108"/>
      <point t="50" value="8.456978565585356"/>
      <point t="51" value="8.411586891769145"/>
      <point t="51.06455525615251" value="8.408558488910966"/>
      <point t="52" value="8.363365549299283"/>
      <point t="53" value="8.31241110078696"/>
      <point t="54" value="8.258824889745474"/>
      <point t="55" value="8.202705362054003"/>
      <point t="56" value="8.144148143405578"/>
      <point t="57" value="8.083246116881577"/>
      <point t="57.42661883991717" value="8.056572913118673"/>
      <point t="58" value="8.019816724593122"/>
      <point t="59" value="7.952725531714004"/>
      <point t="60" value="7.881938359129601"/>
      <point t="61" value="7.807570405694678"/>
      <point t="61.57276094690278" value="7.763406160669312"/>
      <point t="62" value="7.729735096405025"/>
      <point t="63" value="7.648567669574583"/>
      <point t="64" value="7.564228502891935"/>
      <point t="65" value="7.476874318632939"/>
      <point t="66" value="7.386656521516821"/>
      <point t="67" value="7.29372135185735"/>
      <point t="68" value="7.198210048110118"/>
      <point t="69" value="7.100259015883109"/>
      <point t="70" value="7.000000002159464"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (77 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.998471014478472"/>
      <point t="2" value="12.000028428980126"/>
      <point t="3" value="12.004496450639186"/>
      <point t="4" value="12.011709620843924"/>
      <point t="5" value="12.021511864715798"/>
      <point t="6" value="12.033755662031924"/>
      <point t="7" value="12.04830132170216"/>
      <point t="8" value="12.065016343614896"/>
      <point t="9" value="12.083774853988588"/>
      <point t="10" value="12.10445710324657"/>
      <point t="11" value="12.126949017847299"/>
      <point t="12" value="12.151141797820483"/>
      <point t="13" value="12.176931554601003"/>
      <point t="14" value="12.20421898363658"/>
      <point t="15" value="12.23290906740633"/>
      <point t="16" value="12.262910805186461"/>
      <point t="17" value="12.294136966327649"/>
      <point t="18" value="12.326503864425314"/>
      <point t="19" value="12.359931150360248"/>
      <point t="20" value="12.394341621167232"/>
      <point t="21" value="12.429661043998902"/>
      <point t="22" value="12.465817994468384"/>
      <point t="22.618267744540653" value="12.488561522665595"/>
      <point t="23" value="12.502743485641693"/>
      <point t="24" value="12.540361609376216"/>
      <point t="25" value="12.578586455810449"/>
      <point t="26" value="12.617334286309937"/>
      <point t="27" value="12.656524297672746"/>
      <point t="28" value="12.696078458320114"/>
      <point t="29" value="12.73592135689242"/>
      <point t="30" value="12.775980060128749"/>
      <point t="31" value="12.816183980473266"/>
      <point t="32" value="12.856464752499079"/>
      <point t="33" value="12.8967561170384"/>
      <point t="34" value="12.936993812646676"/>
      <point t="35" value="12.977115473447935"/>
      <point t="36" value="13.017060533364038"/>
      <point t="36.14331481729988" value="13.02276731821807"/>
      <point t="37" value="13.056844418090293"/>
      <point t="38" value="13.096534699362042"/>
      <point t="39" value="13.136075600651239"/>
      <point t="40" value="13.17541075922402"/>
      <point t="41" value="13.214485239529129"/>
      <point t="41.69824890629253" value="13.241585772577475"/>
      <point t="42" value="13.253245327514412"/>
      <point t="43" value="13.291628280879474"/>
      <point t="44" value="13.329555493978466"/>
      <point t="45" value="13.366948450328396"/>
      <point t="46" value="13.403730302976667"/>
      <point t="47" value="13.43982576417388"/>
      <point t="48" value="13.475161001786317"/>
      <point t="49" value="13.509663538175907"/>
      <point t="50" value="13.543262153122493"/>
      <point t="51" value="13.575886789935657"/>
      <point t="51.06455525615251" value="13.57795777765636"/>
      <point t="52" value="13.607648732854928"/>
      <point t="53" value="13.638708134605318"/>
      <point t="54" value="13.668994416323878"/>
      <point t="55" value="13.698437010059406"/>
      <point t="56" value="13.726966133189022"/>
      <point t="57" value="13.754512705063714"/>
      <point t="57.42661883991717" value="13.765948718324509"/>
      <point t="58" value="13.78100693717288"/>
      <point t="59" value="13.806357539333437"/>
      <point t="60" value="13.830455641197112"/>
      <point t="61" value="13.85319236708001"/>
      <point t="61.57276094690278" value="13.865559970290263"/>
      <point t="62" value="13.874515748525857"/>
      <point t="63" value="13.894776725257723"/>
      <point t="64" value="13.913962357408518"/>
      <point t="65" value="13.931957480658324"/>
      <point t="66" value="13.948646493096618"/>
      <point t="67" value="13.963913112865404"/>
      <point t="68" value="13.977640118214454"/>
      <point t="69" value="13.989709069206468"/>
      <point t="70" value="14.000000007287223"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 70 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 22.618267744540653" confirm="false" label="after 22.618 s (t = 22.618 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 19.079981161751874" confirm="false" label="after 19.08 s (t = 41.698 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 15.728369933624641" confirm="false" label="after 15.728 s (t = 57.427 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 12.573381160082832" confirm="false" label="after 12.573 s (t = 70 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 36.14331481729988" confirm="false" label="after 36.143 s (t = 36.143 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 14.921240438852628" confirm="false" label="after 14.921 s (t = 51.065 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 10.508205690750273" confirm="false" label="after 10.508 s (t = 61.573 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 8.427239053097217" confirm="false" label="after 8.4272 s (t = 70 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 70" confirm="false" label="after 70 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 70" confirm="false" label="after 70 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
