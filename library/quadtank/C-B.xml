<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade C to grade B" alternatives="priority">
  <metadata><grades from="C" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>84c456faa809b56c</problem_hash><status>converged</status><cost>0.6848648733</cost><max_terminal_residual>5.302665862e-09</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:38Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"B","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_C" initial="true" label="Grade C in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_C" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 14) &lt;= 0.42 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change C to B: plant at grade C (x1 = 7 cm ± 0.21 cm, x2 = 14 cm ± 0.42 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_C" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_C" to="Refused_x2" condition="not (abs(x2 - 14) &lt;= 0.42)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_C" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_C" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change C to B (100 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 1.2253 V, then ramp to 1.3529 V in 36.288 s" tag="LC2.ff" target="1.3529197144541945" duration="36.28767784578501" x="-240" y="80">
      <action qualifier="S">LC2.ff = 1.2253060984102029</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.8519 V in 24.184 s" tag="LC2.ff" target="1.8518997124979348" duration="24.183927805416943" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.7919 V in 19.941 s" tag="LC2.ff" target="2.791873081274294" duration="19.94084933077481" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.3195 V in 19.588 s" tag="LC2.ff" target="4.319493548034025" duration="19.587545018023235" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 3.346 V, then ramp to 3.6326 V in 42.734 s" tag="LC1.ff" target="3.63259482580912" duration="42.73352527123502" x="-80" y="80">
      <action qualifier="S">LC1.ff = 3.3459943307627364</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 3.4675 V in 24.779 s" tag="LC1.ff" target="3.4675297400262464" duration="24.779086600459003" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.9216 V in 18.344 s" tag="LC1.ff" target="2.921645648290767" duration="18.34409220951865" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.0099 V in 14.143 s" tag="LC1.ff" target="2.00991574638776" duration="14.14329591878733" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (107 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.933202254702625"/>
      <point t="2" value="6.870757318303639"/>
      <point t="3" value="6.812465233077366"/>
      <point t="4" value="6.758137476782139"/>
      <point t="5" value="6.7075959723163505"/>
      <point t="6" value="6.660672227777639"/>
      <point t="7" value="6.6172065849431805"/>
      <point t="8" value="6.577047557959689"/>
      <point t="9" value="6.5400512484038735"/>
      <point t="10" value="6.506080824643499"/>
      <point t="11" value="6.47500605602484"/>
      <point t="12" value="6.446702893862522"/>
      <point t="13" value="6.4210530928385365"/>
      <point t="14" value="6.397943867236492"/>
      <point t="15" value="6.377267577724157"/>
      <point t="16" value="6.358921444175347"/>
      <point t="17" value="6.3428072823843396"/>
      <point t="18" value="6.328831260632383"/>
      <point t="19" value="6.316903674675928"/>
      <point t="20" value="6.306938739254553"/>
      <point t="21" value="6.298854393020539"/>
      <point t="22" value="6.292572117739433"/>
      <point t="23" value="6.288016767975989"/>
      <point t="24" value="6.285116411749249"/>
      <point t="25" value="6.283802181469828"/>
      <point t="26" value="6.284008131798064"/>
      <point t="27" value="6.285671107844426"/>
      <point t="28" value="6.288730618711176"/>
      <point t="29" value="6.29312871843183"/>
      <point t="30" value="6.298809894433474"/>
      <point t="31" value="6.305720958705713"/>
      <point t="32" value="6.313810948267193"/>
      <point t="33" value="6.323031027448974"/>
      <point t="34" value="6.333334395790741"/>
      <point t="35" value="6.344676202526553"/>
      <point t="36" value="6.357013460223151"/>
      <point t="36.28767784578501" value="6.360741128769912"/>
      <point t="37" value="6.3704502891405985"/>
      <point t="38" value="6.385344804747904"/>
      <point t="39" value="6.401670602909994"/>
      <point t="40" value="6.419379290935413"/>
      <point t="41" value="6.438424297516082"/>
      <point t="42" value="6.458760806226686"/>
      <point t="42.73352527123502" value="6.474474229664228"/>
      <point t="43" value="6.480345607457511"/>
      <point t="44" value="6.503128511028341"/>
      <point t="45" value="6.527045626440065"/>
      <point t="46" value="6.552034239197722"/>
      <point t="47" value="6.578034458233288"/>
      <point t="48" value="6.604989082748036"/>
      <point t="49" value="6.632843476360665"/>
      <point t="50" value="6.661545447078875"/>
      <point t="51" value="6.691045133530847"/>
      <point t="52" value="6.721294897053149"/>
      <point t="53" value="6.752249219167139"/>
      <point t="54" value="6.7838646041948785"/>
      <point t="55" value="6.816099486642514"/>
      <point t="56" value="6.848914143349346"/>
      <point t="57" value="6.882270609750726"/>
      <point t="58" value="6.916132600381529"/>
      <point t="59" value="6.950465433276541"/>
      <point t="60" value="6.985235957866061"/>
      <point t="60.471605651201955" value="7.001776703988039"/>
      <point t="61" value="7.020536507415059"/>
      <point t="62" value="7.056995111636529"/>
      <point t="63" value="7.094663940049051"/>
      <point t="64" value="7.133497469354232"/>
      <point t="65" value="7.173451911507604"/>
      <point t="66" value="7.214485148044362"/>
      <point t="67" value="7.256556666855308"/>
      <point t="67.51261187169402" value="7.278512847667014"/>
      <point t="68" value="7.2996266581017695"/>
      <point t="69" value="7.3436364806466825"/>
      <point t="70" value="7.38850909615459"/>
      <point t="71" value="7.4341697435716005"/>
      <point t="72" value="7.480546767754501"/>
      <point t="73" value="7.527571465842444"/>
      <point t="74" value="7.575177941592476"/>
      <point t="75" value="7.623302967380107"/>
      <point t="76" value="7.671885853791269"/>
      <point t="77" value="7.720868326173635"/>
      <point t="78" value="7.770194407788488"/>
      <point t="79" value="7.819810309162571"/>
      <point t="80" value="7.869664323275284"/>
      <point t="80.41245498197677" value="7.890284505632892"/>
      <point t="81" value="7.9198851787417075"/>
      <point t="82" value="7.971183947877435"/>
      <point t="83" value="8.023583027946616"/>
      <point t="84" value="8.077018588929487"/>
      <point t="85" value="8.131429005414025"/>
      <point t="85.85670408121267" value="8.178772829297959"/>
      <point t="86" value="8.186754731272217"/>
      <point t="87" value="8.242921847566059"/>
      <point t="88" value="8.299816329301976"/>
      <point t="89" value="8.357321108542054"/>
      <point t="90" value="8.415322894866357"/>
      <point t="91" value="8.473711933330284"/>
      <point t="92" value="8.53238177384103"/>
      <point t="93" value="8.591229051025339"/>
      <point t="94" value="8.650153274133114"/>
      <point t="95" value="8.709056625409252"/>
      <point t="96" value="8.767843766837416"/>
      <point t="97" value="8.826421653782925"/>
      <point t="98" value="8.884699355012813"/>
      <point t="99" value="8.942587877965016"/>
      <point t="100" value="8.999999999211452"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (107 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.032076187981934"/>
      <point t="2" value="14.062096842356352"/>
      <point t="3" value="14.09009740930908"/>
      <point t="4" value="14.116113061533051"/>
      <point t="5" value="14.140178708199716"/>
      <point t="6" value="14.162329004401009"/>
      <point t="7" value="14.182598360075618"/>
      <point t="8" value="14.2010209484368"/>
      <point t="9" value="14.217630713915316"/>
      <point t="10" value="14.232461379632637"/>
      <point t="11" value="14.245546454416642"/>
      <point t="12" value="14.256919239371646"/>
      <point t="13" value="14.266612834012934"/>
      <point t="14" value="14.274660141975742"/>
      <point t="15" value="14.281093876307242"/>
      <point t="16" value="14.285946564349628"/>
      <point t="17" value="14.289250552221452"/>
      <point t="18" value="14.291038008903927"/>
      <point t="19" value="14.291340929938167"/>
      <point t="20" value="14.29019114073893"/>
      <point t="21" value="14.287620299529886"/>
      <point t="22" value="14.283659899905242"/>
      <point t="23" value="14.27834127302198"/>
      <point t="24" value="14.271695589426853"/>
      <point t="25" value="14.26375386052211"/>
      <point t="26" value="14.25454693967358"/>
      <point t="27" value="14.244105522964954"/>
      <point t="28" value="14.232460149601803"/>
      <point t="29" value="14.219641201968988"/>
      <point t="30" value="14.20567890534533"/>
      <point t="31" value="14.190603327279257"/>
      <point t="32" value="14.174444376629701"/>
      <point t="33" value="14.157231802276373"/>
      <point t="34" value="14.138995191504174"/>
      <point t="35" value="14.119763968066666"/>
      <point t="36" value="14.099567389933911"/>
      <point t="36.28767784578501" value="14.093582593485404"/>
      <point t="37" value="14.078435884944085"/>
      <point t="38" value="14.056412924191353"/>
      <point t="39" value="14.033549254221255"/>
      <point t="40" value="14.009895387973035"/>
      <point t="41" value="13.98550148858295"/>
      <point t="42" value="13.960417340910446"/>
      <point t="42.73352527123502" value="13.941607252076963"/>
      <point t="43" value="13.934677696833896"/>
      <point t="44" value="13.908046170058547"/>
      <point t="45" value="13.880464350202715"/>
      <point t="46" value="13.851984510977939"/>
      <point t="47" value="13.822658365716613"/>
      <point t="48" value="13.792537037269284"/>
      <point t="49" value="13.76167102810435"/>
      <point t="50" value="13.73011019041907"/>
      <point t="51" value="13.697903696622259"/>
      <point t="52" value="13.66510001029696"/>
      <point t="53" value="13.631746857785883"/>
      <point t="54" value="13.59789120055459"/>
      <point t="55" value="13.563579208492095"/>
      <point t="56" value="13.528856234192386"/>
      <point t="57" value="13.493766788579286"/>
      <point t="58" value="13.458354517680897"/>
      <point t="59" value="13.422662180847544"/>
      <point t="60" value="13.386731630622249"/>
      <point t="60.471605651201955" value="13.369715653949505"/>
      <point t="61" value="13.350604758262248"/>
      <point t="62" value="13.314341848720973"/>
      <point t="63" value="13.278019542720587"/>
      <point t="64" value="13.241713109818809"/>
      <point t="65" value="13.205495680286642"/>
      <point t="66" value="13.16943817720149"/>
      <point t="67" value="13.133609258162863"/>
      <point t="67.51261187169402" value="13.115353183743723"/>
      <point t="68" value="13.097990803287852"/>
      <point t="69" value="13.062116424253535"/>
      <point t="70" value="13.025961665044559"/>
      <point t="71" value="12.989593386613683"/>
      <point t="72" value="12.953075984803577"/>
      <point t="73" value="12.916471388841991"/>
      <point t="74" value="12.879839068137624"/>
      <point t="75" value="12.843236046871459"/>
      <point t="76" value="12.806716925889642"/>
      <point t="77" value="12.770333911265935"/>
      <point t="78" value="12.734136848971746"/>
      <point t="79" value="12.69817326502497"/>
      <point t="80" value="12.662488410494623"/>
      <point t="80.41245498197677" value="12.647861358285477"/>
      <point t="81" value="12.62712678528428"/>
      <point t="82" value="12.592153550537429"/>
      <point t="83" value="12.55764851416754"/>
      <point t="84" value="12.523687772737283"/>
      <point t="85" value="12.490343265973712"/>
      <point t="85.85670408121267" value="12.462318504027268"/>
      <point t="86" value="12.457671877850053"/>
      <point t="87" value="12.425073821020584"/>
      <point t="88" value="12.392226953682005"/>
      <point t="89" value="12.359199381028342"/>
      <point t="90" value="12.326055499954242"/>
      <point t="91" value="12.292856127968475"/>
      <point t="92" value="12.259658635508492"/>
      <point t="93" value="12.226517080742166"/>
      <point t="94" value="12.193482345113694"/>
      <point t="95" value="12.160602268577238"/>
      <point t="96" value="12.127921783834903"/>
      <point t="97" value="12.095483048622865"/>
      <point t="98" value="12.06332557549803"/>
      <point t="99" value="12.031486358619706"/>
      <point t="100" value="11.999999997006112"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 100 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 36.28767784578501" confirm="false" label="after 36.288 s (t = 36.288 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 24.183927805416943" confirm="false" label="after 24.184 s (t = 60.472 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 19.94084933077481" confirm="false" label="after 19.941 s (t = 80.412 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 19.587545018023235" confirm="false" label="after 19.588 s (t = 100 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 42.73352527123502" confirm="false" label="after 42.734 s (t = 42.734 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 24.779086600459003" confirm="false" label="after 24.779 s (t = 67.513 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 18.34409220951865" confirm="false" label="after 18.344 s (t = 85.857 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 14.14329591878733" confirm="false" label="after 14.143 s (t = 100 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 100" confirm="false" label="after 100 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 100" confirm="false" label="after 100 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_B" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
