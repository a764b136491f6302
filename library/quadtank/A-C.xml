<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade A to grade C" alternatives="priority">
  <metadata><grades from="A" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>256ed517fa69ff24</problem_hash><status>converged</status><cost>1.078741338</cost><max_terminal_residual>3.012504024e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"C","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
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
    <ramp id="u1_1" label="u1 to 6.0332 V, then ramp to 5.3787 V in 17.5 s" tag="LC2.ff" target="5.37867554178397" duration="17.5" x="-240" y="80">
      <action qualifier="S">LC2.ff = 6.033161947150755</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 4.3562 V in 17.5 s" tag="LC2.ff" target="4.356160544692823" duration="17.5" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.8095 V in 17.5 s" tag="LC2.ff" target="2.809496019515125" duration="17.5" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 0.32422 V in 17.5 s" tag="LC2.ff" target="0.3242162749085433" duration="17.5" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3347 V, then ramp to 2.2256 V in 17.5 s" tag="LC1.ff" target="2.2256283748185184" duration="17.5" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.3347343768500144</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.1315 V in 17.5 s" tag="LC1.ff" target="2.131473311207826" duration="17.5" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.1261 V in 17.5 s" tag="LC1.ff" target="2.1261325661187174" duration="17.5" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.5255 V in 17.5 s" tag="LC1.ff" target="2.5255123674099473" duration="17.5" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (73 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="7.103981390029561"/>
      <point t="2" value="7.204291454015625"/>
      <point t="3" value="7.30101300224139"/>
      <point t="4" value="7.394225538551795"/>
      <point t="5" value="7.484005486692127"/>
      <point t="6" value="7.57042639650593"/>
      <point t="7" value="7.653559131652182"/>
      <point t="8" value="7.733472040791508"/>
      <point t="9" value="7.810231114184159"/>
      <point t="10" value="7.883900127172238"/>
      <point t="11" value="7.954540771882221"/>
      <point t="12" value="8.022212778482453"/>
      <point t="13" value="8.086974026879366"/>
      <point t="14" value="8.148880649843043"/>
      <point t="15" value="8.207987128388904"/>
      <point t="16" value="8.264346380119216"/>
      <point t="17" value="8.318009841183533"/>
      <point t="17.5" value="8.343846337783484"/>
      <point t="18" value="8.368939435102087"/>
      <point t="19" value="8.41666114007871"/>
      <point t="20" value="8.461149163611248"/>
      <point t="21" value="8.502464827949348"/>
      <point t="22" value="8.540667880255024"/>
      <point t="23" value="8.575816571648405"/>
      <point t="24" value="8.607967731034684"/>
      <point t="25" value="8.63717683425065"/>
      <point t="26" value="8.663498068711425"/>
      <point t="27" value="8.686984393921634"/>
      <point t="28" value="8.707687598311072"/>
      <point t="29" value="8.725658352549562"/>
      <point t="30" value="8.740946259650915"/>
      <point t="31" value="8.753599902202032"/>
      <point t="32" value="8.76366688680709"/>
      <point t="33" value="8.771193885987891"/>
      <point t="34" value="8.776226677803685"/>
      <point t="35" value="8.778810183279512"/>
      <point t="36" value="8.77849015611823"/>
      <point t="37" value="8.774833158062984"/>
      <point t="38" value="8.767913414519224"/>
      <point t="39" value="8.757803499087077"/>
      <point t="40" value="8.744574402437001"/>
      <point t="41" value="8.728295596398416"/>
      <point t="42" value="8.709035096005179"/>
      <point t="43" value="8.686859518450872"/>
      <point t="44" value="8.661834139318389"/>
      <point t="45" value="8.63402294623153"/>
      <point t="46" value="8.603488690157564"/>
      <point t="47" value="8.570292934545417"/>
      <point t="48" value="8.534496102360194"/>
      <point t="49" value="8.496157521144346"/>
      <point t="50" value="8.45533546641796"/>
      <point t="51" value="8.412087203140773"/>
      <point t="52" value="8.366469025850565"/>
      <point t="52.5" value="8.342788555614236"/>
      <point t="53" value="8.318312836418448"/>
      <point t="54" value="8.266369541872681"/>
      <point t="55" value="8.210562465333622"/>
      <point t="56" value="8.151038199631891"/>
      <point t="57" value="8.087939047160862"/>
      <point t="58" value="8.02140313159215"/>
      <point t="59" value="7.951564513208737"/>
      <point t="60" value="7.8785533072069835"/>
      <point t="61" value="7.802495804393281"/>
      <point t="62" value="7.723514593958496"/>
      <point t="63" value="7.641728687927582"/>
      <point t="64" value="7.557253646860352"/>
      <point t="65" value="7.470201706381582"/>
      <point t="66" value="7.380681904132927"/>
      <point t="67" value="7.288800206757204"/>
      <point t="68" value="7.194659636550068"/>
      <point t="69" value="7.098360397443033"/>
      <point t="70" value="7.0000000000183356"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (73 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.998583537745192"/>
      <point t="2" value="12.000219372974255"/>
      <point t="3" value="12.004736023540083"/>
      <point t="4" value="12.011972036424465"/>
      <point t="5" value="12.021775073890135"/>
      <point t="6" value="12.034001115456864"/>
      <point t="7" value="12.048513758383978"/>
      <point t="8" value="12.065183602096557"/>
      <point t="9" value="12.083887702614653"/>
      <point t="10" value="12.104509087183228"/>
      <point t="11" value="12.12693632059327"/>
      <point t="12" value="12.151063115431617"/>
      <point t="13" value="12.176787981085255"/>
      <point t="14" value="12.204013906260858"/>
      <point t="15" value="12.232648070789239"/>
      <point t="16" value="12.26260158324024"/>
      <point t="17" value="12.293789241274855"/>
      <point t="17.5" value="12.309820203465362"/>
      <point t="18" value="12.326132213136503"/>
      <point t="19" value="12.359562468646915"/>
      <point t="20" value="12.393990130974496"/>
      <point t="21" value="12.429325290502062"/>
      <point t="22" value="12.46548147902959"/>
      <point t="23" value="12.502375470737993"/>
      <point t="24" value="12.539927098219959"/>
      <point t="25" value="12.57805908184809"/>
      <point t="26" value="12.616696871651843"/>
      <point t="27" value="12.655768500549328"/>
      <point t="28" value="12.69520444749248"/>
      <point t="29" value="12.734937510018975"/>
      <point t="30" value="12.774902685260423"/>
      <point t="31" value="12.815037058376067"/>
      <point t="32" value="12.855279698214542"/>
      <point t="33" value="12.895571559436412"/>
      <point t="34" value="12.935855390358714"/>
      <point t="35" value="12.976075646310933"/>
      <point t="36" value="13.01625229436478"/>
      <point t="37" value="13.056389555218873"/>
      <point t="38" value="13.096411097129359"/>
      <point t="39" value="13.13624262511434"/>
      <point t="40" value="13.175811765479056"/>
      <point t="41" value="13.215047959788057"/>
      <point t="42" value="13.253882362681125"/>
      <point t="43" value="13.29224774518253"/>
      <point t="44" value="13.330078402750836"/>
      <point t="45" value="13.367310067745166"/>
      <point t="46" value="13.403879825824061"/>
      <point t="47" value="13.439726035863483"/>
      <point t="48" value="13.47478825322415"/>
      <point t="49" value="13.509007156098939"/>
      <point t="50" value="13.54232447417598"/>
      <point t="51" value="13.574682920299432"/>
      <point t="52" value="13.606026123674729"/>
      <point t="52.5" value="13.621299628180601"/>
      <point t="53" value="13.636386640040584"/>
      <point t="54" value="13.666218652571203"/>
      <point t="55" value="13.69550664542471"/>
      <point t="56" value="13.724146083998548"/>
      <point t="57" value="13.752033510234494"/>
      <point t="58" value="13.779066381685217"/>
      <point t="59" value="13.805142909710767"/>
      <point t="60" value="13.830161896280712"/>
      <point t="61" value="13.85402256866518"/>
      <point t="62" value="13.876624410748274"/>
      <point t="63" value="13.897866989743306"/>
      <point t="64" value="13.917649776961477"/>
      <point t="65" value="13.935871961151031"/>
      <point t="66" value="13.952432252744975"/>
      <point t="67" value="13.967228677138369"/>
      <point t="68" value="13.980158354850538"/>
      <point t="69" value="13.99111726610203"/>
      <point t="70" value="13.999999997010303"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 70 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 17.5 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 35 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 52.5 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 70 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 17.5 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 35 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 52.5 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 17.5" confirm="false" label="after 17.5 s (t = 70 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 70" confirm="false" label="after 70 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 70" confirm="false" label="after 70 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
