<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade C to grade A" alternatives="priority">
  <metadata><grades from="C" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>46ba832120677f78</problem_hash><status>converged</status><cost>0.7863621523</cost><max_terminal_residual>1.700758645e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"A","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
  <step id="Grade_C" initial="true" label="Grade C in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_C" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 14) &lt;= 0.42 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change C to A: plant at grade C (x1 = 7 cm ± 0.21 cm, x2 = 14 cm ± 0.42 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_C" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade C's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_C" to="Refused_x2" condition="not (abs(x2 - 14) &lt;= 0.42)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.42 cm of grade C's 14 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_C" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_C" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change C to A (70 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 0.72203 V, then ramp to 1.0297 V in 17.5 s" tag="LC2.ff" target="1.0296857593387625" duration="17.5" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.7220327697371407</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.745 V in 17.5 s" tag="LC2.ff" target="1.7450027625897375" duration="17.5" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.1552 V in 17.5 s" tag="LC2.ff" target="3.1551778749667685" duration="17.5" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 5.3049 V in 17.5 s" tag="LC2.ff" target="5.304913400378998" duration="17.5" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3871 V, then ramp to 2.5362 V in 17.5 s" tag="LC1.ff" target="2.536197692328219" duration="17.5" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.387074836650404</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.6487 V in 17.5 s" tag="LC1.ff" target="2.6487208751947966" duration="17.5" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.5851 V in 17.5 s" tag="LC1.ff" target="2.5851300426618655" duration="17.5" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.0688 V in 17.5 s" tag="LC1.ff" target="2.0688230966203274" duration="17.5" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (73 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.9153862342264265"/>
      <point t="2" value="6.833472531525819"/>
      <point t="3" value="6.7542235527705"/>
      <point t="4" value="6.677603444698508"/>
      <point t="5" value="6.603575887869267"/>
      <point t="6" value="6.532104144571882"/>
      <point t="7" value="6.4631511052605894"/>
      <point t="8" value="6.396679335312272"/>
      <point t="9" value="6.33265112043086"/>
      <point t="10" value="6.271028512070425"/>
      <point t="11" value="6.211773371006222"/>
      <point t="12" value="6.154847410926535"/>
      <point t="13" value="6.100212240723031"/>
      <point t="14" value="6.047829405148706"/>
      <point t="15" value="5.997660426104474"/>
      <point t="16" value="5.949666840062304"/>
      <point t="17" value="5.903810237879456"/>
      <point t="17.5" value="5.88167132617415"/>
      <point t="18" value="5.860149771000939"/>
      <point t="19" value="5.819223274682041"/>
      <point t="20" value="5.78106800600272"/>
      <point t="21" value="5.745623529613414"/>
      <point t="22" value="5.71283021220958"/>
      <point t="23" value="5.682629255824615"/>
      <point t="24" value="5.654962727136897"/>
      <point t="25" value="5.629773585518555"/>
      <point t="26" value="5.607005708491395"/>
      <point t="27" value="5.586603914961592"/>
      <point t="28" value="5.568513986080793"/>
      <point t="29" value="5.552682683784827"/>
      <point t="30" value="5.5390577667922765"/>
      <point t="31" value="5.527588004688334"/>
      <point t="32" value="5.518223189440089"/>
      <point t="33" value="5.510914144841095"/>
      <point t="34" value="5.5056127336557825"/>
      <point t="35" value="5.502271862845083"/>
      <point t="36" value="5.501503869180026"/>
      <point t="37" value="5.503884777760364"/>
      <point t="38" value="5.509316310897518"/>
      <point t="39" value="5.5177034655029455"/>
      <point t="40" value="5.528954448162406"/>
      <point t="41" value="5.5429806077810015"/>
      <point t="42" value="5.559696366136822"/>
      <point t="43" value="5.57901914681977"/>
      <point t="44" value="5.60086930274812"/>
      <point t="45" value="5.62517004249215"/>
      <point t="46" value="5.651847355651754"/>
      <point t="47" value="5.680829937530806"/>
      <point t="48" value="5.712049113355338"/>
      <point t="49" value="5.745438762274829"/>
      <point t="50" value="5.780935241376181"/>
      <point t="51" value="5.81847730992855"/>
      <point t="52" value="5.858006054063774"/>
      <point t="52.5" value="5.878497636734701"/>
      <point t="53" value="5.899640512902214"/>
      <point t="54" value="5.944344683297693"/>
      <point t="55" value="5.992152937351109"/>
      <point t="56" value="6.04292625391878"/>
      <point t="57" value="6.0965316775534255"/>
      <point t="58" value="6.152842026018158"/>
      <point t="59" value="6.211735609155541"/>
      <point t="60" value="6.273095959573858"/>
      <point t="61" value="6.33681157527281"/>
      <point t="62" value="6.4027756732428"/>
      <point t="63" value="6.470885953912972"/>
      <point t="64" value="6.54104437615773"/>
      <point t="65" value="6.613156942303312"/>
      <point t="66" value="6.68713349313982"/>
      <point t="67" value="6.762887512215404"/>
      <point t="68" value="6.840335939298359"/>
      <point t="69" value="6.919398992645664"/>
      <point t="70" value="6.999999999693099"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (73 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.002446364394135"/>
      <point t="2" value="14.002738628153224"/>
      <point t="3" value="14.000924014655073"/>
      <point t="4" value="13.997049707147983"/>
      <point t="5" value="13.991162858729536"/>
      <point t="6" value="13.983310601307751"/>
      <point t="7" value="13.973540053476135"/>
      <point t="8" value="13.961898327999785"/>
      <point t="9" value="13.948432537705"/>
      <point t="10" value="13.93318980154206"/>
      <point t="11" value="13.916217248417574"/>
      <point t="12" value="13.897562021266108"/>
      <point t="13" value="13.87727127960941"/>
      <point t="14" value="13.855392200656732"/>
      <point t="15" value="13.831971980973174"/>
      <point t="16" value="13.807057834507079"/>
      <point t="17" value="13.7806969929188"/>
      <point t="17.5" value="13.766988824998664"/>
      <point t="18" value="13.752929207779008"/>
      <point t="19" value="13.723767048544708"/>
      <point t="20" value="13.693276570467376"/>
      <point t="21" value="13.661532505772628"/>
      <point t="22" value="13.62860958641443"/>
      <point t="23" value="13.594582494874109"/>
      <point t="24" value="13.559525813350401"/>
      <point t="25" value="13.52351396833692"/>
      <point t="26" value="13.486621171710572"/>
      <point t="27" value="13.448921359039149"/>
      <point t="28" value="13.410488124929262"/>
      <point t="29" value="13.371394655790656"/>
      <point t="30" value="13.331713660054982"/>
      <point t="31" value="13.29151729723339"/>
      <point t="32" value="13.250877104648277"/>
      <point t="33" value="13.20986392417042"/>
      <point t="34" value="13.168547826965904"/>
      <point t="35" value="13.126998039985754"/>
      <point t="36" value="13.085136903837753"/>
      <point t="37" value="13.042922402352419"/>
      <point t="38" value="13.000474985765305"/>
      <point t="39" value="12.957912836214062"/>
      <point t="40" value="12.915351643743495"/>
      <point t="41" value="12.872904395066993"/>
      <point t="42" value="12.830681176413806"/>
      <point t="43" value="12.788788993122752"/>
      <point t="44" value="12.747331607344135"/>
      <point t="45" value="12.706409395145805"/>
      <point t="46" value="12.6661192238874"/>
      <point t="47" value="12.626554350482984"/>
      <point t="48" value="12.587804340710488"/>
      <point t="49" value="12.549955009400023"/>
      <point t="50" value="12.513088381028085"/>
      <point t="51" value="12.477282669969323"/>
      <point t="52" value="12.442612279419093"/>
      <point t="52.5" value="12.425725041693521"/>
      <point t="53" value="12.409049398511238"/>
      <point t="54" value="12.376093746156103"/>
      <point t="55" value="12.343768354077618"/>
      <point t="56" value="12.312190873748476"/>
      <point t="57" value="12.281472533794801"/>
      <point t="58" value="12.251718209202192"/>
      <point t="59" value="12.223026525024126"/>
      <point t="60" value="12.195489988584713"/>
      <point t="61" value="12.16919514755771"/>
      <point t="62" value="12.1442227682082"/>
      <point t="63" value="12.120648030296136"/>
      <point t="64" value="12.098540734907898"/>
      <point t="65" value="12.077965520925865"/>
      <point t="66" value="12.058982088491666"/>
      <point t="67" value="12.04164542517767"/>
      <point t="68" value="12.026006033288953"/>
      <point t="69" value="12.01211015618833"/>
      <point t="70" value="12.000000001780757"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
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
  <step id="Grade_A" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
