<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade B to grade C" alternatives="priority">
  <metadata><grades from="B" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>31d8bf59fdb93b6f</problem_hash><status>converged</status><cost>0.8667296211</cost><max_terminal_residual>2.479742633e-09</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"C","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
  <step id="Grade_B" initial="true" label="Grade B in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_B" to="Change" condition="abs(x1 - 9) &lt;= 0.27 and abs(x2 - 12) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change B to C: plant at grade B (x1 = 9 cm ± 0.27 cm, x2 = 12 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_B" to="Refused_x1" condition="not (abs(x1 - 9) &lt;= 0.27)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_B" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_B" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_B" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change B to C (100 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 5.0644 V, then ramp to 4.8697 V in 25 s" tag="LC2.ff" target="4.869714376701484" duration="25" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.064426121962775</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 4.3264 V in 25 s" tag="LC2.ff" target="4.326411443334979" duration="25" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.2572 V in 25 s" tag="LC2.ff" target="3.257213207714682" duration="25" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 1.1553 V in 25 s" tag="LC2.ff" target="1.155306937099382" duration="25" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.0771 V, then ramp to 1.9834 V in 25 s" tag="LC1.ff" target="1.9834228734818922" duration="25" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.077121206945688</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.8751 V in 25 s" tag="LC1.ff" target="1.8750647434882974" duration="25" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 1.8804 V in 25 s" tag="LC1.ff" target="1.8804308081638335" duration="25" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.8935 V in 25 s" tag="LC1.ff" target="2.893462839280032" duration="25" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (101 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.080335700696878"/>
      <point t="2" value="9.156997027590965"/>
      <point t="3" value="9.230083901016728"/>
      <point t="4" value="9.299693470480502"/>
      <point t="5" value="9.365920241591326"/>
      <point t="6" value="9.42885619331926"/>
      <point t="7" value="9.488590886184387"/>
      <point t="8" value="9.545211562126903"/>
      <point t="9" value="9.598803236863025"/>
      <point t="10" value="9.649448785502422"/>
      <point t="11" value="9.697229021972014"/>
      <point t="12" value="9.742222772740126"/>
      <point t="13" value="9.784506945460011"/>
      <point t="14" value="9.82415659293105"/>
      <point t="15" value="9.861244972752651"/>
      <point t="16" value="9.895843603096298"/>
      <point t="17" value="9.928022314883103"/>
      <point t="18" value="9.957849300706762"/>
      <point t="19" value="9.985391160753007"/>
      <point t="20" value="10.010712945986489"/>
      <point t="21" value="10.033878198824043"/>
      <point t="22" value="10.054948991512187"/>
      <point t="23" value="10.073985962420736"/>
      <point t="24" value="10.09104835034654"/>
      <point t="25" value="10.106194027132101"/>
      <point t="26" value="10.119246107524098"/>
      <point t="27" value="10.130030890067406"/>
      <point t="28" value="10.13860897276141"/>
      <point t="29" value="10.145039596703793"/>
      <point t="30" value="10.149380678740288"/>
      <point t="31" value="10.151688842629152"/>
      <point t="32" value="10.152019449044854"/>
      <point t="33" value="10.150426624356788"/>
      <point t="34" value="10.146963288184702"/>
      <point t="35" value="10.141681179856597"/>
      <point t="36" value="10.134630883828896"/>
      <point t="37" value="10.125861854253404"/>
      <point t="38" value="10.115422438604348"/>
      <point t="39" value="10.103359900582042"/>
      <point t="40" value="10.089720442272917"/>
      <point t="41" value="10.07454922560138"/>
      <point t="42" value="10.057890393260985"/>
      <point t="43" value="10.039787088926818"/>
      <point t="44" value="10.020281477118898"/>
      <point t="45" value="9.99941476241772"/>
      <point t="46" value="9.977227208296213"/>
      <point t="47" value="9.953758155571514"/>
      <point t="48" value="9.929046040362069"/>
      <point t="49" value="9.903128411773135"/>
      <point t="50" value="9.876041949171881"/>
      <point t="51" value="9.847472894083168"/>
      <point t="52" value="9.817123504435889"/>
      <point t="53" value="9.785052731195265"/>
      <point t="54" value="9.751318071437746"/>
      <point t="55" value="9.715975594047034"/>
      <point t="56" value="9.679079966265775"/>
      <point t="57" value="9.640684479370762"/>
      <point t="58" value="9.600841074818389"/>
      <point t="59" value="9.559600370162185"/>
      <point t="60" value="9.517011684876795"/>
      <point t="61" value="9.473123066121477"/>
      <point t="62" value="9.427981314398194"/>
      <point t="63" value="9.381632009174776"/>
      <point t="64" value="9.33411953442883"/>
      <point t="65" value="9.28548710402988"/>
      <point t="66" value="9.23577678706159"/>
      <point t="67" value="9.185029533068446"/>
      <point t="68" value="9.133285197176493"/>
      <point t="69" value="9.080582564956075"/>
      <point t="70" value="9.026959377199711"/>
      <point t="71" value="8.972452354541277"/>
      <point t="72" value="8.91709722186457"/>
      <point t="73" value="8.860928732496788"/>
      <point t="74" value="8.803980692189981"/>
      <point t="75" value="8.746285982897422"/>
      <point t="76" value="8.68720702368853"/>
      <point t="77" value="8.626204329100066"/>
      <point t="78" value="8.563451523341106"/>
      <point t="79" value="8.499114570730601"/>
      <point t="80" value="8.43335176928742"/>
      <point t="81" value="8.366313786002065"/>
      <point t="82" value="8.29814373062026"/>
      <point t="83" value="8.228977264737761"/>
      <point t="84" value="8.158942742628733"/>
      <point t="85" value="8.08816137990599"/>
      <point t="86" value="8.016747446030733"/>
      <point t="87" value="7.944808476207604"/>
      <point t="88" value="7.872445500115035"/>
      <point t="89" value="7.799753282004659"/>
      <point t="90" value="7.726820569586817"/>
      <point t="91" value="7.65373034901819"/>
      <point t="92" value="7.580560102472292"/>
      <point t="93" value="7.5073820659927035"/>
      <point t="94" value="7.434263485584885"/>
      <point t="95" value="7.361266869622762"/>
      <point t="96" value="7.288450236177533"/>
      <point t="97" value="7.215867353814072"/>
      <point t="98" value="7.143567974931587"/>
      <point t="99" value="7.071598061217298"/>
      <point t="100" value="7.000000000213078"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (101 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.97231025145129"/>
      <point t="2" value="11.947603049695209"/>
      <point t="3" value="11.925748801717985"/>
      <point t="4" value="11.906624929563653"/>
      <point t="5" value="11.890115280222982"/>
      <point t="6" value="11.8761096058068"/>
      <point t="7" value="11.864503103657032"/>
      <point t="8" value="11.855196008381682"/>
      <point t="9" value="11.848093228303124"/>
      <point t="10" value="11.843104019336135"/>
      <point t="11" value="11.84014169156739"/>
      <point t="12" value="11.839123345037486"/>
      <point t="13" value="11.83996962999051"/>
      <point t="14" value="11.842604528747792"/>
      <point t="15" value="11.846955157288237"/>
      <point t="16" value="11.852951583357415"/>
      <point t="17" value="11.860526659993466"/>
      <point t="18" value="11.869615872181992"/>
      <point t="19" value="11.88015719567812"/>
      <point t="20" value="11.892090966439298"/>
      <point t="21" value="11.905359759761499"/>
      <point t="22" value="11.919908278095567"/>
      <point t="23" value="11.935683246577193"/>
      <point t="24" value="11.952633316094241"/>
      <point t="25" value="11.970708972319821"/>
      <point t="26" value="11.989851309175155"/>
      <point t="27" value="12.00999487170156"/>
      <point t="28" value="12.031083222698339"/>
      <point t="29" value="12.053061940627646"/>
      <point t="30" value="12.075878523464047"/>
      <point t="31" value="12.099482300226837"/>
      <point t="32" value="12.123824347360932"/>
      <point t="33" value="12.148857410074948"/>
      <point t="34" value="12.17453582847274"/>
      <point t="35" value="12.200815468041448"/>
      <point t="36" value="12.227653654264683"/>
      <point t="37" value="12.255009110668608"/>
      <point t="38" value="12.282841900608362"/>
      <point t="39" value="12.311113371969384"/>
      <point t="40" value="12.339786104959279"/>
      <point t="41" value="12.368823862759589"/>
      <point t="42" value="12.398191544342458"/>
      <point t="43" value="12.427855140277662"/>
      <point t="44" value="12.457781690140612"/>
      <point t="45" value="12.487939242505096"/>
      <point t="46" value="12.518296816671876"/>
      <point t="47" value="12.548824366159767"/>
      <point t="48" value="12.579492744221955"/>
      <point t="49" value="12.610273670585093"/>
      <point t="50" value="12.641139700108969"/>
      <point t="51" value="12.672131153908259"/>
      <point t="52" value="12.703276535357793"/>
      <point t="53" value="12.734532227909522"/>
      <point t="54" value="12.765855833400337"/>
      <point t="55" value="12.79720612240002"/>
      <point t="56" value="12.828542986282697"/>
      <point t="57" value="12.85982739291511"/>
      <point t="58" value="12.891021343466353"/>
      <point t="59" value="12.922087831492922"/>
      <point t="60" value="12.952990803889332"/>
      <point t="61" value="12.983695123591945"/>
      <point t="62" value="13.014166534093432"/>
      <point t="63" value="13.044371625270234"/>
      <point t="64" value="13.074277800940335"/>
      <point t="65" value="13.103853247601934"/>
      <point t="66" value="13.133066904663522"/>
      <point t="67" value="13.16188843574861"/>
      <point t="68" value="13.19028820131252"/>
      <point t="69" value="13.218237232247127"/>
      <point t="70" value="13.245707204606198"/>
      <point t="71" value="13.272670415239055"/>
      <point t="72" value="13.299099758347465"/>
      <point t="73" value="13.324968703061918"/>
      <point t="74" value="13.350251271747325"/>
      <point t="75" value="13.374922019148196"/>
      <point t="76" value="13.399569640540731"/>
      <point t="77" value="13.42475168512025"/>
      <point t="78" value="13.450397299443445"/>
      <point t="79" value="13.47643680625855"/>
      <point t="80" value="13.502801637663863"/>
      <point t="81" value="13.529424269896726"/>
      <point t="82" value="13.556238159529236"/>
      <point t="83" value="13.583177680868443"/>
      <point t="84" value="13.610178064460175"/>
      <point t="85" value="13.63717533644068"/>
      <point t="86" value="13.66410625857421"/>
      <point t="87" value="13.690908268891178"/>
      <point t="88" value="13.717519422407893"/>
      <point t="89" value="13.743878332197111"/>
      <point t="90" value="13.769924110368741"/>
      <point t="91" value="13.795596308689117"/>
      <point t="92" value="13.820834858744682"/>
      <point t="93" value="13.845580011390316"/>
      <point t="94" value="13.869772275240042"/>
      <point t="95" value="13.8933523539565"/>
      <point t="96" value="13.916261082047109"/>
      <point t="97" value="13.938439358824239"/>
      <point t="98" value="13.959828080241953"/>
      <point t="99" value="13.980368068306124"/>
      <point t="100" value="13.999999997518948"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 100 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 25" confirm="false" label="after 25 s (t = 25 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 25" confirm="false" label="after 25 s (t = 50 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 25" confirm="false" label="after 25 s (t = 75 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 25" confirm="false" label="after 25 s (t = 100 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 25" confirm="false" label="after 25 s (t = 25 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 25" confirm="false" label="after 25 s (t = 50 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 25" confirm="false" label="after 25 s (t = 75 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 25" confirm="false" label="after 25 s (t = 100 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 100" confirm="false" label="after 100 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 100" confirm="false" label="after 100 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
