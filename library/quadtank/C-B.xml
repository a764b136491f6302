<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade C to grade B" alternatives="priority">
  <metadata><grades from="C" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>84c456faa809b56c</problem_hash><status>converged</status><cost>0.6848648725</cost><max_terminal_residual>3.311375174e-09</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:53Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"B","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_C" initial="true" label="Grade C in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.42 cm of grade C's 2.7689 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.42 cm of grade C's 8.1416 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_C" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 14) &lt;= 0.42 and abs(x3 - 2.7689486379902384) &lt;= 0.42 and abs(x4 - 8.141595901541645) &lt;= 0.42 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change C to B: plant at grade C (x1 = 7 cm ± 0.21 cm, x2 = 14 cm ± 0.42 cm, x3 = 2.7689 cm ± 0.42 cm, x4 = 8.1416 cm ± 0.42 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_C" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_C" to="Refused_x2" condition="not (abs(x2 - 14) &lt;= 0.42)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_C" to="Refused_x3" condition="not (abs(x3 - 2.7689486379902384) &lt;= 0.42)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.42 cm of grade C's 2.7689 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_C" to="Refused_x4" condition="not (abs(x4 - 8.141595901541645) &lt;= 0.42)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.42 cm of grade C's 8.1416 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_C" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_C" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change C to B (100 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 1.2253 V, then ramp to 1.3529 V in 36.288 s" tag="LC2.ff" target="1.3529228626100547" duration="36.28809878660545" x="-240" y="80">
      <action qualifier="S">LC2.ff = 1.2253053554600297</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.8519 V in 24.184 s" tag="LC2.ff" target="1.8519181265701907" duration="24.184077229832006" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.7919 V in 19.941 s" tag="LC2.ff" target="2.791900621883544" duration="19.940695280415298" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.3195 V in 19.587 s" tag="LC2.ff" target="4.319495989432664" duration="19.587128703147243" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 3.346 V, then ramp to 3.6326 V in 42.733 s" tag="LC1.ff" target="3.632594296943575" duration="42.73325291132255" x="-80" y="80">
      <action qualifier="S">LC1.ff = 3.3459936791684433</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 3.4675 V in 24.779 s" tag="LC1.ff" target="3.4675306323569286" duration="24.779411082729013" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.9216 V in 18.344 s" tag="LC1.ff" target="2.9216321067887767" duration="18.34433711963338" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.0099 V in 14.143 s" tag="LC1.ff" target="2.0099130496523143" duration="14.142998886315056" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (107 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.933202230223275"/>
      <point t="2" value="6.870757270515941"/>
      <point t="3" value="6.81246516334337"/>
      <point t="4" value="6.758137386632646"/>
      <point t="5" value="6.707595863431363"/>
      <point t="6" value="6.6606721019691255"/>
      <point t="7" value="6.617206444139801"/>
      <point t="8" value="6.577047404193227"/>
      <point t="9" value="6.540051083797119"/>
      <point t="10" value="6.506080651399418"/>
      <point t="11" value="6.475005876416852"/>
      <point t="12" value="6.4467027102257655"/>
      <point t="13" value="6.421052907562012"/>
      <point t="14" value="6.397943682755959"/>
      <point t="15" value="6.377267396515746"/>
      <point t="16" value="6.358921268749772"/>
      <point t="17" value="6.342807115281673"/>
      <point t="18" value="6.328831104417335"/>
      <point t="19" value="6.316903531933559"/>
      <point t="20" value="6.306938612586428"/>
      <point t="21" value="6.298854285041215"/>
      <point t="22" value="6.292572031073293"/>
      <point t="23" value="6.288016705254419"/>
      <point t="24" value="6.285116375608006"/>
      <point t="25" value="6.283802174546767"/>
      <point t="26" value="6.284008156731009"/>
      <point t="27" value="6.285671167269268"/>
      <point t="28" value="6.288730715260234"/>
      <point t="29" value="6.2931288547322355"/>
      <point t="30" value="6.298810073105889"/>
      <point t="31" value="6.305721182363069"/>
      <point t="32" value="6.313811219513547"/>
      <point t="33" value="6.3230313488786765"/>
      <point t="34" value="6.333334769987377"/>
      <point t="35" value="6.3446766320623444"/>
      <point t="36" value="6.357013947658159"/>
      <point t="36.28809878660545" value="6.360747145207101"/>
      <point t="37" value="6.370450669482209"/>
      <point t="38" value="6.38534502970003"/>
      <point t="39" value="6.401670694333864"/>
      <point t="40" value="6.419379270241911"/>
      <point t="41" value="6.438424185675916"/>
      <point t="42" value="6.458760623779934"/>
      <point t="42.73325291132255" value="6.474468051218027"/>
      <point t="43" value="6.480345374265514"/>
      <point t="44" value="6.503128241636604"/>
      <point t="45" value="6.527045333559323"/>
      <point t="46" value="6.552033935693564"/>
      <point t="47" value="6.5780341571077425"/>
      <point t="48" value="6.6049887971224726"/>
      <point t="49" value="6.632843219460217"/>
      <point t="50" value="6.661545232218125"/>
      <point t="51" value="6.691044974100785"/>
      <point t="52" value="6.721294806509328"/>
      <point t="53" value="6.752249211018713"/>
      <point t="54" value="6.783864691994731"/>
      <point t="55" value="6.816099683978103"/>
      <point t="56" value="6.848914463834403"/>
      <point t="57" value="6.882271067017729"/>
      <point t="58" value="6.916133208074652"/>
      <point t="59" value="6.950466205045388"/>
      <point t="60" value="6.985236907359855"/>
      <point t="60.47217601643746" value="7.00179780006188"/>
      <point t="61" value="7.020537382662096"/>
      <point t="62" value="7.056995705090807"/>
      <point t="63" value="7.094664286062041"/>
      <point t="64" value="7.13349760177518"/>
      <point t="65" value="7.173451863692741"/>
      <point t="66" value="7.214484952865841"/>
      <point t="67" value="7.256556356710928"/>
      <point t="67.51266399405156" value="7.278514736674939"/>
      <point t="68" value="7.299626265175298"/>
      <point t="69" value="7.343636037845233"/>
      <point t="70" value="7.3885086351970175"/>
      <point t="71" value="7.434169294721876"/>
      <point t="72" value="7.480546359878429"/>
      <point t="73" value="7.527571126461183"/>
      <point t="74" value="7.575177696933351"/>
      <point t="75" value="7.623302842424704"/>
      <point t="76" value="7.671885872320991"/>
      <point t="77" value="7.720868510812852"/>
      <point t="78" value="7.770194780045404"/>
      <point t="79" value="7.81981088946792"/>
      <point t="80" value="7.8696651310189765"/>
      <point t="80.41287129685276" value="7.89030624088174"/>
      <point t="81" value="7.919885977425392"/>
      <point t="82" value="7.971184570830295"/>
      <point t="83" value="8.02358348539649"/>
      <point t="84" value="8.077018890258808"/>
      <point t="85" value="8.131429159186634"/>
      <point t="85.85700111368494" value="8.178789389933609"/>
      <point t="86" value="8.186754745459698"/>
      <point t="87" value="8.24292174148443"/>
      <point t="88" value="8.299816127831107"/>
      <point t="89" value="8.357320834768768"/>
      <point t="90" value="8.415322570152082"/>
      <point t="91" value="8.47371157737264"/>
      <point t="92" value="8.532381404731135"/>
      <point t="93" value="8.591228685300198"/>
      <point t="94" value="8.650152926823774"/>
      <point t="95" value="8.70905631008459"/>
      <point t="96" value="8.76784349564391"/>
      <point t="97" value="8.826421437480542"/>
      <point t="98" value="8.884699203007107"/>
      <point t="99" value="8.942587798335445"/>
      <point t="100" value="8.999999998736062"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (107 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.032076168349427"/>
      <point t="2" value="14.062096804055425"/>
      <point t="3" value="14.090097353354922"/>
      <point t="4" value="14.116112988992352"/>
      <point t="5" value="14.140178620191046"/>
      <point t="6" value="14.162328902095174"/>
      <point t="7" value="14.182598244696026"/>
      <point t="8" value="14.201020821259794"/>
      <point t="9" value="14.217630576270485"/>
      <point t="10" value="14.232461232903121"/>
      <point t="11" value="14.245546300039415"/>
      <point t="12" value="14.256919078837765"/>
      <point t="13" value="14.266612668867781"/>
      <point t="14" value="14.274659973819235"/>
      <point t="15" value="14.281093706794017"/>
      <point t="16" value="14.28594639518921"/>
      <point t="17" value="14.28925038517837"/>
      <point t="18" value="14.29103784579782"/>
      <point t="19" value="14.291340772643855"/>
      <point t="20" value="14.29019099118644"/>
      <point t="21" value="14.287620159704456"/>
      <point t="22" value="14.283659771847281"/>
      <point t="23" value="14.278341158826986"/>
      <point t="24" value="14.271695491245305"/>
      <point t="25" value="14.2637537805593"/>
      <point t="26" value="14.25454688018941"/>
      <point t="27" value="14.244105486273696"/>
      <point t="28" value="14.232460138071787"/>
      <point t="29" value="14.219641218022273"/>
      <point t="30" value="14.205678951457301"/>
      <point t="31" value="14.190603405978187"/>
      <point t="32" value="14.174444490496239"/>
      <point t="33" value="14.157231953943008"/>
      <point t="34" value="14.13899538365461"/>
      <point t="35" value="14.119764203435171"/>
      <point t="36" value="14.099567671304584"/>
      <point t="36.28809878660545" value="14.093574075024764"/>
      <point t="37" value="14.078436212817953"/>
      <point t="38" value="14.05641329296933"/>
      <point t="39" value="14.033549658650092"/>
      <point t="40" value="14.009895823536263"/>
      <point t="41" value="13.98550195150029"/>
      <point t="42" value="13.960417828135972"/>
      <point t="42.73325291132255" value="13.941614801447054"/>
      <point t="43" value="13.934678176263331"/>
      <point t="44" value="13.908046560830726"/>
      <point t="45" value="13.880464655639495"/>
      <point t="46" value="13.851984735076242"/>
      <point t="47" value="13.822658513141695"/>
      <point t="48" value="13.792537113346867"/>
      <point t="49" value="13.761671038811631"/>
      <point t="50" value="13.730110142374581"/>
      <point t="51" value="13.69790359707463"/>
      <point t="52" value="13.665099867112595"/>
      <point t="53" value="13.631746679435587"/>
      <point t="54" value="13.597890996099153"/>
      <point t="55" value="13.56357898756696"/>
      <point t="56" value="13.528856006991377"/>
      <point t="57" value="13.493766565837461"/>
      <point t="58" value="13.45835431065668"/>
      <point t="59" value="13.422662001304056"/>
      <point t="60" value="13.38673149080805"/>
      <point t="60.47217601643746" value="13.369694933121766"/>
      <point t="61" value="13.350604667787511"/>
      <point t="62" value="13.314341801382069"/>
      <point t="63" value="13.278019531299055"/>
      <point t="64" value="13.241713128577596"/>
      <point t="65" value="13.20549572494494"/>
      <point t="66" value="13.169438244904237"/>
      <point t="67" value="13.13360934744708"/>
      <point t="67.51266399405156" value="13.115351431927776"/>
      <point t="68" value="13.097990930140696"/>
      <point t="69" value="13.062116594347634"/>
      <point t="70" value="13.025961864247657"/>
      <point t="71" value="12.98959360219862"/>
      <point t="72" value="12.953076205399306"/>
      <point t="73" value="12.916471604382998"/>
      <point t="74" value="12.879839269812184"/>
      <point t="75" value="12.843236227069044"/>
      <point t="76" value="12.806717078147875"/>
      <point t="77" value="12.770334030217377"/>
      <point t="78" value="12.734136930290864"/>
      <point t="79" value="12.698173305375514"/>
      <point t="80" value="12.6624884074777"/>
      <point t="80.41287129685276" value="12.64784660158742"/>
      <point t="81" value="12.627126734236857"/>
      <point t="82" value="12.592153434140752"/>
      <point t="83" value="12.557648314503435"/>
      <point t="84" value="12.52368747282"/>
      <point t="85" value="12.49034284971908"/>
      <point t="85.85700111368494" value="12.462308351127957"/>
      <point t="86" value="12.45767137546189"/>
      <point t="87" value="12.425073484488548"/>
      <point t="88" value="12.392226759903538"/>
      <point t="89" value="12.359199307770941"/>
      <point t="90" value="12.32605552582139"/>
      <point t="91" value="12.292856232366237"/>
      <point t="92" value="12.259658798612191"/>
      <point t="93" value="12.226517283463693"/>
      <point t="94" value="12.19348256906961"/>
      <point t="95" value="12.16060249605769"/>
      <point t="96" value="12.127921997773509"/>
      <point t="97" value="12.095483232567581"/>
      <point t="98" value="12.06332571358307"/>
      <point t="99" value="12.031486435538593"/>
      <point t="100" value="11.999999997985817"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 100 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 36.28809878660545" confirm="false" label="after 36.288 s (t = 36.288 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 24.184077229832006" confirm="false" label="after 24.184 s (t = 60.472 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 19.940695280415298" confirm="false" label="after 19.941 s (t = 80.413 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 19.587128703147243" confirm="false" label="after 19.587 s (t = 100 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 42.73325291132255" confirm="false" label="after 42.733 s (t = 42.733 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 24.779411082729013" confirm="false" label="after 24.779 s (t = 67.513 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 18.34433711963338" confirm="false" label="after 18.344 s (t = 85.857 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 14.142998886315056" confirm="false" label="after 14.143 s (t = 100 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 100" confirm="false" label="after 100 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 100" confirm="false" label="after 100 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_B" final="true" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
