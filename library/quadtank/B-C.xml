<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade B to grade C" alternatives="priority">
  <metadata><grades from="B" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>a5b14ca2589ec11a</problem_hash><status>converged</status><cost>0.8658259674</cost><max_terminal_residual>4.426368605e-09</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:53Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"C","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_B" initial="true" label="Grade B in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.36 cm of grade B's 4.906 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.36 cm of grade B's 5.2061 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_B" to="Change" condition="abs(x1 - 9) &lt;= 0.27 and abs(x2 - 12) &lt;= 0.36 and abs(x3 - 4.906022792362697) &lt;= 0.36 and abs(x4 - 5.206074452539352) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change B to C: plant at grade B (x1 = 9 cm ± 0.27 cm, x2 = 12 cm ± 0.36 cm, x3 = 4.906 cm ± 0.36 cm, x4 = 5.2061 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_B" to="Refused_x1" condition="not (abs(x1 - 9) &lt;= 0.27)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.27 cm of grade B's 9 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_B" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade B's 12 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_B" to="Refused_x3" condition="not (abs(x3 - 4.906022792362697) &lt;= 0.36)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.36 cm of grade B's 4.906 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_B" to="Refused_x4" condition="not (abs(x4 - 5.206074452539352) &lt;= 0.36)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.36 cm of grade B's 5.2061 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_B" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_B" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change B to C (100 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 5.0865 V, then ramp to 4.7444 V in 33.618 s" tag="LC2.ff" target="4.744429256815261" duration="33.61840406563345" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.086496253031279</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.9354 V in 27.378 s" tag="LC2.ff" target="3.935437839223047" duration="27.377685903748166" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.7023 V in 21.861 s" tag="LC2.ff" target="2.702319377642394" duration="21.86138991396423" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 1.0819 V in 17.143 s" tag="LC2.ff" target="1.0819373718759007" duration="17.142520116654154" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.0788 V, then ramp to 1.8481 V in 60.38 s" tag="LC1.ff" target="1.8480557479913982" duration="60.38023326105457" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.0788395055979247</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.9806 V in 17.03 s" tag="LC1.ff" target="1.980560000450962" duration="17.02962638206303" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.3644 V in 12.233 s" tag="LC1.ff" target="2.3643721892199916" duration="12.232656756989599" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 3.0361 V in 10.357 s" tag="LC1.ff" target="3.036073951156039" duration="10.357483599892802" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (107 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.081033169980259"/>
      <point t="2" value="9.158302958192998"/>
      <point t="3" value="9.23191082698602"/>
      <point t="4" value="9.301955411686412"/>
      <point t="5" value="9.36853265190065"/>
      <point t="6" value="9.431735912746348"/>
      <point t="7" value="9.49165609668889"/>
      <point t="8" value="9.548381746691854"/>
      <point t="9" value="9.60199914162354"/>
      <point t="10" value="9.652592384656883"/>
      <point t="11" value="9.70024348511744"/>
      <point t="12" value="9.745032434642358"/>
      <point t="13" value="9.787037277952152"/>
      <point t="14" value="9.82633417876277"/>
      <point t="15" value="9.862997481282665"/>
      <point t="16" value="9.897099767653827"/>
      <point t="17" value="9.928711911693748"/>
      <point t="18" value="9.957903129253948"/>
      <point t="19" value="9.984741025487807"/>
      <point t="20" value="10.009291639229337"/>
      <point t="21" value="10.031619484845786"/>
      <point t="22" value="10.051787591729115"/>
      <point t="23" value="10.069857541446298"/>
      <point t="24" value="10.085889503035803"/>
      <point t="25" value="10.099942266524534"/>
      <point t="26" value="10.112073274584587"/>
      <point t="27" value="10.122338652738323"/>
      <point t="28" value="10.13079323829155"/>
      <point t="29" value="10.137490607808031"/>
      <point t="30" value="10.142483103359158"/>
      <point t="31" value="10.145821857965212"/>
      <point t="32" value="10.147556819892806"/>
      <point t="33" value="10.147736775863976"/>
      <point t="33.61840406563345" value="10.147090772480738"/>
      <point t="34" value="10.146362022931887"/>
      <point t="35" value="10.143004077852924"/>
      <point t="36" value="10.137594608033757"/>
      <point t="37" value="10.130189105322295"/>
      <point t="38" value="10.120841827221593"/>
      <point t="39" value="10.109605824758681"/>
      <point t="40" value="10.096532968326585"/>
      <point t="41" value="10.08167397339345"/>
      <point t="42" value="10.065078425226531"/>
      <point t="43" value="10.046794802858523"/>
      <point t="44" value="10.026870502361778"/>
      <point t="45" value="10.005351859426337"/>
      <point t="46" value="9.982284171421236"/>
      <point t="47" value="9.957711718808376"/>
      <point t="48" value="9.93167778612282"/>
      <point t="49" value="9.904224682355952"/>
      <point t="50" value="9.875393761058742"/>
      <point t="51" value="9.845225439819071"/>
      <point t="52" value="9.813759219516594"/>
      <point t="53" value="9.78103370307756"/>
      <point t="54" value="9.747086613991431"/>
      <point t="55" value="9.711954814385603"/>
      <point t="56" value="9.675674322821347"/>
      <point t="57" value="9.638280331846154"/>
      <point t="58" value="9.599807225171492"/>
      <point t="59" value="9.560288594604039"/>
      <point t="60" value="9.519757256682425"/>
      <point t="60.38023326105457" value="9.50408685251481"/>
      <point t="60.996089969381615" value="9.478410805447897"/>
      <point t="61" value="9.478246642324185"/>
      <point t="62" value="9.435355791902209"/>
      <point t="63" value="9.390713765852825"/>
      <point t="64" value="9.34439855096262"/>
      <point t="65" value="9.296485801598463"/>
      <point t="66" value="9.24704887374621"/>
      <point t="67" value="9.196158860502948"/>
      <point t="68" value="9.14388462933743"/>
      <point t="69" value="9.090292861334726"/>
      <point t="70" value="9.035448091904758"/>
      <point t="71" value="8.979412752960304"/>
      <point t="72" value="8.92224721637872"/>
      <point t="73" value="8.864009838610754"/>
      <point t="74" value="8.804757006310991"/>
      <point t="75" value="8.744543182823698"/>
      <point t="76" value="8.683420955370707"/>
      <point t="77" value="8.621441082806866"/>
      <point t="77.4098596431176" value="8.595801668712344"/>
      <point t="78" value="8.558655058791448"/>
      <point t="79" value="8.495151103570201"/>
      <point t="80" value="8.431043472629108"/>
      <point t="81" value="8.366441525598422"/>
      <point t="82" value="8.301448948461843"/>
      <point t="82.85747988334585" value="8.245482600609835"/>
      <point t="83" value="8.236150837669916"/>
      <point t="84" value="8.169848106229104"/>
      <point t="85" value="8.10217893372282"/>
      <point t="86" value="8.033250222184162"/>
      <point t="87" value="7.963163666692471"/>
      <point t="88" value="7.892015925948582"/>
      <point t="89" value="7.819898798890375"/>
      <point t="89.6425164001072" value="7.773091525992337"/>
      <point t="90" value="7.746900175385593"/>
      <point t="91" value="7.673141751362299"/>
      <point t="92" value="7.598792739879938"/>
      <point t="93" value="7.524015506651591"/>
      <point t="94" value="7.448961347247351"/>
      <point t="95" value="7.3737708624089375"/>
      <point t="96" value="7.298574370861095"/>
      <point t="97" value="7.223492350496788"/>
      <point t="98" value="7.148635897897437"/>
      <point t="99" value="7.07410719749364"/>
      <point t="100" value="6.999999995631109"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (107 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.972374189776351"/>
      <point t="2" value="11.947750043791169"/>
      <point t="3" value="11.925994064310604"/>
      <point t="4" value="11.906980056136318"/>
      <point t="5" value="11.890588504569125"/>
      <point t="6" value="11.876706028414961"/>
      <point t="7" value="11.865224896467522"/>
      <point t="8" value="11.856042599693152"/>
      <point t="9" value="11.849061469857237"/>
      <point t="10" value="11.844188338047337"/>
      <point t="11" value="11.84133422866176"/>
      <point t="12" value="11.840414082662567"/>
      <point t="13" value="11.841346507429627"/>
      <point t="14" value="11.844053549627189"/>
      <point t="15" value="11.848460488209854"/>
      <point t="16" value="11.85449564530545"/>
      <point t="17" value="11.862090212893653"/>
      <point t="18" value="11.871178093530483"/>
      <point t="19" value="11.881695753550122"/>
      <point t="20" value="11.89358208788254"/>
      <point t="21" value="11.906778294404642"/>
      <point t="22" value="11.921227757242862"/>
      <point t="23" value="11.936875939477964"/>
      <point t="24" value="11.95367028221791"/>
      <point t="25" value="11.971560110023686"/>
      <point t="26" value="11.990496543845753"/>
      <point t="27" value="12.01043241897387"/>
      <point t="28" value="12.031322207157308"/>
      <point t="29" value="12.053121944655004"/>
      <point t="30" value="12.07578916487954"/>
      <point t="31" value="12.099282833346955"/>
      <point t="32" value="12.123563287312432"/>
      <point t="33" value="12.148592179805899"/>
      <point t="33.61840406563345" value="12.1644284289199"/>
      <point t="34" value="12.174332266352057"/>
      <point t="35" value="12.200740685159657"/>
      <point t="36" value="12.22776676176844"/>
      <point t="37" value="12.25536085927915"/>
      <point t="38" value="12.283474983032447"/>
      <point t="39" value="12.312062706886246"/>
      <point t="40" value="12.341079106725685"/>
      <point t="41" value="12.37048069578513"/>
      <point t="42" value="12.400225363999414"/>
      <point t="43" value="12.430272320619713"/>
      <point t="44" value="12.460582039877071"/>
      <point t="45" value="12.491116209689016"/>
      <point t="46" value="12.521837682705252"/>
      <point t="47" value="12.552710430211299"/>
      <point t="48" value="12.583699497933516"/>
      <point t="49" value="12.614770964554365"/>
      <point t="50" value="12.645891901615927"/>
      <point t="51" value="12.677030336067919"/>
      <point t="52" value="12.708155213858982"/>
      <point t="53" value="12.73923636589434"/>
      <point t="54" value="12.770244475076332"/>
      <point t="55" value="12.801151045124985"/>
      <point t="56" value="12.83192837074139"/>
      <point t="57" value="12.862549508983147"/>
      <point t="58" value="12.89298825216821"/>
      <point t="59" value="12.923219101583351"/>
      <point t="60" value="12.953217242778445"/>
      <point t="60.38023326105457" value="12.964557420354135"/>
      <point t="60.996089969381615" value="12.982910478999278"/>
      <point t="61" value="12.98302709903172"/>
      <point t="62" value="13.012882389372342"/>
      <point t="63" value="13.042763892072276"/>
      <point t="64" value="13.07262395156826"/>
      <point t="65" value="13.102416038414965"/>
      <point t="66" value="13.132094700375163"/>
      <point t="67" value="13.161615516677788"/>
      <point t="68" value="13.190935054182987"/>
      <point t="69" value="13.220010824964863"/>
      <point t="70" value="13.248801245730816"/>
      <point t="71" value="13.277265598868748"/>
      <point t="72" value="13.305363994965075"/>
      <point t="73" value="13.333057336707098"/>
      <point t="74" value="13.360307284104561"/>
      <point t="75" value="13.387076220930812"/>
      <point t="76" value="13.413327222302524"/>
      <point t="77" value="13.439024023324757"/>
      <point t="77.4098596431176" value="13.449387692810111"/>
      <point t="78" value="13.464257448869013"/>
      <point t="79" value="13.48952795912234"/>
      <point t="80" value="13.51485459295196"/>
      <point t="81" value="13.540195819239516"/>
      <point t="82" value="13.565510724247016"/>
      <point t="82.85747988334585" value="13.587166180955355"/>
      <point t="83" value="13.59075896737356"/>
      <point t="84" value="13.615892749705216"/>
      <point t="85" value="13.640843909323607"/>
      <point t="86" value="13.66554173659097"/>
      <point t="87" value="13.689916336854008"/>
      <point t="88" value="13.713898554803933"/>
      <point t="89" value="13.737419899239383"/>
      <point t="89.6425164001072" value="13.752257976026975"/>
      <point t="90" value="13.760478359463653"/>
      <point t="91" value="13.783755656031488"/>
      <point t="92" value="13.80738758907049"/>
      <point t="93" value="13.831296848110753"/>
      <point t="94" value="13.855406544152343"/>
      <point t="95" value="13.879640127510477"/>
      <point t="96" value="13.903921303502909"/>
      <point t="97" value="13.928173945415873"/>
      <point t="98" value="13.952322004477896"/>
      <point t="99" value="13.976289416442196"/>
      <point t="100" value="14.000000003817835"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 100 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 33.61840406563345" confirm="false" label="after 33.618 s (t = 33.618 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 27.377685903748166" confirm="false" label="after 27.378 s (t = 60.996 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 21.86138991396423" confirm="false" label="after 21.861 s (t = 82.857 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 17.142520116654154" confirm="false" label="after 17.143 s (t = 100 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 60.38023326105457" confirm="false" label="after 60.38 s (t = 60.38 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 17.02962638206303" confirm="false" label="after 17.03 s (t = 77.41 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.232656756989599" confirm="false" label="after 12.233 s (t = 89.643 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 10.357483599892802" confirm="false" label="after 10.357 s (t = 100 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 100" confirm="false" label="after 100 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 100" confirm="false" label="after 100 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" final="true" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
