<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.2" name="quadtank: grade C to grade A" alternatives="priority">
  <metadata><grades from="C" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>d640b709eb792869</problem_hash><status>converged</status><cost>0.7862796335</cost><max_terminal_residual>7.548012881e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T12:11:53Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"A","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
  <step id="Grade_C" initial="true" label="Grade C in production" x="0" y="0"/>
  <step id="Refused_x1" final="true" label="start refused: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" final="true" label="start refused: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="80"/>
  <step id="Refused_x3" final="true" label="start refused: x3 is not within 0.42 cm of grade C's 2.7689 cm" x="480" y="80"/>
  <step id="Refused_x4" final="true" label="start refused: x4 is not within 0.42 cm of grade C's 8.1416 cm" x="640" y="80"/>
  <step id="Refused_LC1_mode" final="true" label="start refused: loop LC1 is not in automatic mode" x="800" y="80"/>
  <step id="Refused_LC2_mode" final="true" label="start refused: loop LC2 is not in automatic mode" x="960" y="80"/>
  <transition id="Start" from="Grade_C" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 14) &lt;= 0.42 and abs(x3 - 2.7689486379902384) &lt;= 0.42 and abs(x4 - 8.141595901541645) &lt;= 0.42 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change C to A: plant at grade C (x1 = 7 cm ± 0.21 cm, x2 = 14 cm ± 0.42 cm, x3 = 2.7689 cm ± 0.42 cm, x4 = 8.1416 cm ± 0.42 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_C" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_C" to="Refused_x2" condition="not (abs(x2 - 14) &lt;= 0.42)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="40"/>
  <transition id="Refuse_x3" from="Grade_C" to="Refused_x3" condition="not (abs(x3 - 2.7689486379902384) &lt;= 0.42)" priority="3" confirm="false" label="refuse the start: x3 is not within 0.42 cm of grade C's 2.7689 cm" x="480" y="40"/>
  <transition id="Refuse_x4" from="Grade_C" to="Refused_x4" condition="not (abs(x4 - 8.141595901541645) &lt;= 0.42)" priority="4" confirm="false" label="refuse the start: x4 is not within 0.42 cm of grade C's 8.1416 cm" x="640" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_C" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="5" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="800" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_C" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="6" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="960" y="40"/>
  <macrostep id="Change" label="change C to A (70 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 0.70431 V, then ramp to 1.1445 V in 21.587 s" tag="LC2.ff" target="1.1445181698564344" duration="21.586828660602425" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.7043058197474986</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.9639 V in 16.71 s" tag="LC2.ff" target="1.9638970485103706" duration="16.710440013057553" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.2777 V in 15.259 s" tag="LC2.ff" target="3.277713214138383" duration="15.259027520462816" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 5.3084 V in 16.444 s" tag="LC2.ff" target="5.30837534916593" duration="16.443703805877206" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3936 V, then ramp to 2.6412 V in 32.268 s" tag="LC1.ff" target="2.641197263670062" duration="32.26803088971596" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.3935841706829297</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.6172 V in 15.652 s" tag="LC1.ff" target="2.6171989517869996" duration="15.65220867605526" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.4109 V in 12.109 s" tag="LC1.ff" target="2.410889848580548" duration="12.109361378628897" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.0279 V in 9.9704 s" tag="LC1.ff" target="2.02793969351693" duration="9.970399055599884" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (77 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.914851608344386"/>
      <point t="2" value="6.832523200399672"/>
      <point t="3" value="6.752974172001513"/>
      <point t="4" value="6.6761635780057"/>
      <point t="5" value="6.602050177171591"/>
      <point t="6" value="6.530592476777218"/>
      <point t="7" value="6.461748775747887"/>
      <point t="8" value="6.395477208151526"/>
      <point t="9" value="6.33173578540068"/>
      <point t="10" value="6.270482438432817"/>
      <point t="11" value="6.21167505800342"/>
      <point t="12" value="6.155271535201749"/>
      <point t="13" value="6.101229800343358"/>
      <point t="14" value="6.049507860651539"/>
      <point t="15" value="6.000063838142577"/>
      <point t="16" value="5.952856004128035"/>
      <point t="17" value="5.907842815368159"/>
      <point t="18" value="5.864982946277153"/>
      <point t="19" value="5.82423532169907"/>
      <point t="20" value="5.785559148046026"/>
      <point t="21" value="5.748913941699993"/>
      <point t="21.586828660602425" value="5.728338967822982"/>
      <point t="22" value="5.714341540325567"/>
      <point t="23" value="5.682507798108958"/>
      <point t="24" value="5.653517703967926"/>
      <point t="25" value="5.627310344761097"/>
      <point t="26" value="5.603825624037145"/>
      <point t="27" value="5.583004303100531"/>
      <point t="28" value="5.564788037850088"/>
      <point t="29" value="5.549119413108328"/>
      <point t="30" value="5.535941973619091"/>
      <point t="31" value="5.525200251898434"/>
      <point t="32" value="5.516839792962472"/>
      <point t="32.26803088971596" value="5.514996705590751"/>
      <point t="33" value="5.510805641660123"/>
      <point t="34" value="5.507030013547419"/>
      <point t="35" value="5.50543970175651"/>
      <point t="36" value="5.505963864909371"/>
      <point t="37" value="5.5085340415433635"/>
      <point t="38" value="5.513084089094374"/>
      <point t="38.29726867365998" value="5.514808941493416"/>
      <point t="39" value="5.519856319342068"/>
      <point t="40" value="5.529653952398913"/>
      <point t="41" value="5.542443778979106"/>
      <point t="42" value="5.55814022717588"/>
      <point t="43" value="5.576660545676493"/>
      <point t="44" value="5.597924753266064"/>
      <point t="45" value="5.6218555851611525"/>
      <point t="46" value="5.648378436805301"/>
      <point t="47" value="5.677421305383913"/>
      <point t="47.92023956577122" value="5.70631445537991"/>
      <point t="48" value="5.708914726364584"/>
      <point t="49" value="5.742783694381198"/>
      <point t="50" value="5.778931137094414"/>
      <point t="51" value="5.817259310439253"/>
      <point t="52" value="5.857674718582223"/>
      <point t="53" value="5.900087925406469"/>
      <point t="53.556296194122794" value="5.924515327708874"/>
      <point t="54" value="5.944536780031092"/>
      <point t="55" value="5.991865781421108"/>
      <point t="56" value="6.042164009758322"/>
      <point t="57" value="6.095329428683216"/>
      <point t="58" value="6.151264200662749"/>
      <point t="59" value="6.209874525335871"/>
      <point t="60" value="6.271070481072552"/>
      <point t="60.029600944400116" value="6.272920442778868"/>
      <point t="61" value="6.334757796286148"/>
      <point t="62" value="6.400811273807553"/>
      <point t="63" value="6.4691017016940675"/>
      <point t="64" value="6.5395053969721575"/>
      <point t="65" value="6.611903888361609"/>
      <point t="66" value="6.686183615149931"/>
      <point t="67" value="6.7622356424497925"/>
      <point t="68" value="6.839955391406831"/>
      <point t="69" value="6.91924238391146"/>
      <point t="70" value="7.000000000727039"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (77 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.002625091732767"/>
      <point t="2" value="14.003054013512582"/>
      <point t="3" value="14.001337034852666"/>
      <point t="4" value="13.997524405342533"/>
      <point t="5" value="13.991666364308998"/>
      <point t="6" value="13.983813149253454"/>
      <point t="7" value="13.974015003004997"/>
      <point t="8" value="13.962322180345561"/>
      <point t="9" value="13.948784952816752"/>
      <point t="10" value="13.933453613622731"/>
      <point t="11" value="13.916378479805566"/>
      <point t="12" value="13.897609894935231"/>
      <point t="13" value="13.87719822954559"/>
      <point t="14" value="13.855193880302632"/>
      <point t="15" value="13.831647269354617"/>
      <point t="16" value="13.806608839790758"/>
      <point t="17" value="13.780129053085744"/>
      <point t="18" value="13.752258382062562"/>
      <point t="19" value="13.723047304641815"/>
      <point t="20" value="13.692546295746494"/>
      <point t="21" value="13.660805816393346"/>
      <point t="21.586828660602425" value="13.641622749118545"/>
      <point t="22" value="13.62787670561609"/>
      <point t="23" value="13.593824214847798"/>
      <point t="24" value="13.558731674943314"/>
      <point t="25" value="13.522683458288183"/>
      <point t="26" value="13.485763750191278"/>
      <point t="27" value="13.448056464303964"/>
      <point t="28" value="13.409645155773047"/>
      <point t="29" value="13.370612929721108"/>
      <point t="30" value="13.331042346757055"/>
      <point t="31" value="13.291015326272962"/>
      <point t="32" value="13.250613047796925"/>
      <point t="32.26803088971596" value="13.239730562223112"/>
      <point t="33" value="13.209839978531498"/>
      <point t="34" value="13.168579874834412"/>
      <point t="35" value="13.126903942365216"/>
      <point t="36" value="13.084892440940422"/>
      <point t="37" value="13.042624376175892"/>
      <point t="38" value="13.000177406174062"/>
      <point t="38.29726867365998" value="12.98753604814638"/>
      <point t="39" value="12.957630592510014"/>
      <point t="40" value="12.915090311637224"/>
      <point t="41" value="12.872677382580841"/>
      <point t="42" value="12.830509846494616"/>
      <point t="43" value="12.788702532082654"/>
      <point t="44" value="12.747366860099888"/>
      <point t="45" value="12.706610668229064"/>
      <point t="46" value="12.666538059490426"/>
      <point t="47" value="12.62724927474375"/>
      <point t="47.92023956577122" value="12.591869591388226"/>
      <point t="48" value="12.588839068911858"/>
      <point t="49" value="12.551126586161525"/>
      <point t="50" value="12.514002084410984"/>
      <point t="51" value="12.477554825844587"/>
      <point t="52" value="12.44186989648353"/>
      <point t="53" value="12.407028216333998"/>
      <point t="53.556296194122794" value="12.38803943881663"/>
      <point t="54" value="12.373107265625578"/>
      <point t="55" value="12.340201350805087"/>
      <point t="56" value="12.308423580117893"/>
      <point t="57" value="12.277882021979767"/>
      <point t="58" value="12.248678380396125"/>
      <point t="59" value="12.22090809615048"/>
      <point t="60" value="12.194660478299445"/>
      <point t="60.029600944400116" value="12.193907601099761"/>
      <point t="61" value="12.169709627132239"/>
      <point t="62" value="12.145790619067112"/>
      <point t="63" value="12.122982459756845"/>
      <point t="64" value="12.101358989143673"/>
      <point t="65" value="12.080988809083992"/>
      <point t="66" value="12.061935506358234"/>
      <point t="67" value="12.044257879656211"/>
      <point t="68" value="12.028010167456134"/>
      <point t="69" value="12.013242274979035"/>
      <point t="70" value="11.999999998431118"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 70 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 21.586828660602425" confirm="false" label="after 21.587 s (t = 21.587 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 16.710440013057553" confirm="false" label="after 16.71 s (t = 38.297 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 15.259027520462816" confirm="false" label="after 15.259 s (t = 53.556 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 16.443703805877206" confirm="false" label="after 16.444 s (t = 70 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 32.26803088971596" confirm="false" label="after 32.268 s (t = 32.268 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 15.65220867605526" confirm="false" label="after 15.652 s (t = 47.92 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.109361378628897" confirm="false" label="after 12.109 s (t = 60.03 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.970399055599884" confirm="false" label="after 9.9704 s (t = 70 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 70" confirm="false" label="after 70 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 70" confirm="false" label="after 70 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_A" final="true" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
