<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade C to grade A" alternatives="priority">
  <metadata><grades from="C" to="A"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>d640b709eb792869</problem_hash><status>converged</status><cost>0.7862796327</cost><max_terminal_residual>9.69221059e-09</max_terminal_residual><horizon>70</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:38Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"A","horizon":70.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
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
    <ramp id="u1_1" label="u1 to 0.70431 V, then ramp to 1.1445 V in 21.587 s" tag="LC2.ff" target="1.1445188697754523" duration="21.586851921684865" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.7043056966549932</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.9639 V in 16.71 s" tag="LC2.ff" target="1.9638986100789437" duration="16.710439365805907" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.2777 V in 15.259 s" tag="LC2.ff" target="3.277714719044333" duration="15.259018565511198" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 5.3084 V in 16.444 s" tag="LC2.ff" target="5.308375432901767" duration="16.44369014699803" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade A's 2.887 V" tag="LC2.ff" value="2.8870102244930282" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.3936 V, then ramp to 2.6412 V in 32.268 s" tag="LC1.ff" target="2.641197245413621" duration="32.268025999168536" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.3935841569561953</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 2.6172 V in 15.652 s" tag="LC1.ff" target="2.617198991376581" duration="15.652208473524496" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.4109 V in 12.109 s" tag="LC1.ff" target="2.4108899350393136" duration="12.109363724561284" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.0279 V in 9.9704 s" tag="LC1.ff" target="2.027939696630014" duration="9.970401802745684" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade A's 2.4321 V" tag="LC1.ff" value="2.4320794667727537" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 7 cm (77 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.914851604498576"/>
      <point t="2" value="6.832523193293836"/>
      <point t="3" value="6.752974162213815"/>
      <point t="4" value="6.676163566106471"/>
      <point t="5" value="6.602050163723117"/>
      <point t="6" value="6.530592462333554"/>
      <point t="7" value="6.46174876085469"/>
      <point t="8" value="6.395477193345914"/>
      <point t="9" value="6.331735771211102"/>
      <point t="10" value="6.270482425378945"/>
      <point t="11" value="6.2116750465960715"/>
      <point t="12" value="6.155271525942796"/>
      <point t="13" value="6.101229793725709"/>
      <point t="14" value="6.049507857159078"/>
      <point t="15" value="6.000063838250167"/>
      <point t="16" value="5.952856008301519"/>
      <point t="17" value="5.907842824064354"/>
      <point t="18" value="5.864982959943936"/>
      <point t="19" value="5.8242353407753695"/>
      <point t="20" value="5.78555917296194"/>
      <point t="21" value="5.748913972876827"/>
      <point t="21.586851921684865" value="5.728338200784475"/>
      <point t="22" value="5.714341569067019"/>
      <point t="23" value="5.682507813123041"/>
      <point t="24" value="5.653517707377158"/>
      <point t="25" value="5.627310338641641"/>
      <point t="26" value="5.603825610419264"/>
      <point t="27" value="5.583004283969164"/>
      <point t="28" value="5.564788015145469"/>
      <point t="29" value="5.549119388726675"/>
      <point t="30" value="5.535941949413331"/>
      <point t="31" value="5.525200229678996"/>
      <point t="32" value="5.516839774498114"/>
      <point t="32.268025999168536" value="5.514996720538093"/>
      <point t="33" value="5.510805628648581"/>
      <point t="34" value="5.507030007574696"/>
      <point t="35" value="5.505439704378399"/>
      <point t="36" value="5.505963877655918"/>
      <point t="37" value="5.508534065919169"/>
      <point t="38" value="5.513084126578951"/>
      <point t="38.29729128749077" value="5.514809120768"/>
      <point t="39" value="5.519856351683952"/>
      <point t="40" value="5.529653973068025"/>
      <point t="41" value="5.542443789813373"/>
      <point t="42" value="5.558140229978323"/>
      <point t="43" value="5.5766605422157305"/>
      <point t="44" value="5.597924745276891"/>
      <point t="45" value="5.6218555743451875"/>
      <point t="46" value="5.648378424831676"/>
      <point t="47" value="5.677421293890014"/>
      <point t="47.92023447269303" value="5.706314280192644"/>
      <point t="48" value="5.708914716956205"/>
      <point t="49" value="5.742783688524548"/>
      <point t="50" value="5.778931136159256"/>
      <point t="51" value="5.817259315785188"/>
      <point t="52" value="5.857674731558552"/>
      <point t="53" value="5.900087947352142"/>
      <point t="53.55630985300197" value="5.924515962139369"/>
      <point t="54" value="5.944536804588774"/>
      <point t="55" value="5.9918657998192595"/>
      <point t="56" value="6.042164022686178"/>
      <point t="57" value="6.095329436830597"/>
      <point t="58" value="6.151264204719703"/>
      <point t="59" value="6.209874525992388"/>
      <point t="60" value="6.2710704790183245"/>
      <point t="60.029598197254316" value="6.2729202688657955"/>
      <point t="61" value="6.334757792140264"/>
      <point t="62" value="6.400811268106595"/>
      <point t="63" value="6.469101694969132"/>
      <point t="64" value="6.539505389748998"/>
      <point t="65" value="6.61190388116075"/>
      <point t="66" value="6.6861836084867905"/>
      <point t="67" value="6.762235636834836"/>
      <point t="68" value="6.839955387345726"/>
      <point t="69" value="6.919242381905244"/>
      <point t="70" value="7.000000001272308"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (77 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.002625091271494"/>
      <point t="2" value="14.003054012524498"/>
      <point t="3" value="14.001337033287728"/>
      <point t="4" value="13.997524403166343"/>
      <point t="5" value="13.991666361502942"/>
      <point t="6" value="13.983813145814842"/>
      <point t="7" value="13.9740149989472"/>
      <point t="8" value="13.962322175698137"/>
      <point t="9" value="13.948784947625565"/>
      <point t="10" value="13.933453607950069"/>
      <point t="11" value="13.916378473730253"/>
      <point t="12" value="13.897609888552687"/>
      <point t="13" value="13.87719822296796"/>
      <point t="14" value="13.85519387365881"/>
      <point t="15" value="13.831647262790325"/>
      <point t="16" value="13.806608833468575"/>
      <point t="17" value="13.780129047185113"/>
      <point t="18" value="13.752258376779832"/>
      <point t="19" value="13.723047300190165"/>
      <point t="20" value="13.69254629235596"/>
      <point t="21" value="13.660805814310706"/>
      <point t="21.586851921684865" value="13.641621979553614"/>
      <point t="22" value="13.62787670503766"/>
      <point t="23" value="13.593824215419426"/>
      <point t="24" value="13.558731676240546"/>
      <point t="25" value="13.522683459955113"/>
      <point t="26" value="13.48576375194095"/>
      <point t="27" value="13.448056465918542"/>
      <point t="28" value="13.409645157103858"/>
      <point t="29" value="13.370612930688525"/>
      <point t="30" value="13.33104234735019"/>
      <point t="31" value="13.291015326549193"/>
      <point t="32" value="13.250613047881235"/>
      <point t="32.268025999168536" value="13.23973076103381"/>
      <point t="33" value="13.209839977624965"/>
      <point t="34" value="13.168579872914936"/>
      <point t="35" value="13.126903939849942"/>
      <point t="36" value="13.084892438308634"/>
      <point t="37" value="13.042624373967453"/>
      <point t="38" value="13.000177404987696"/>
      <point t="38.29729128749077" value="12.987535085439475"/>
      <point t="39" value="12.957630592726998"/>
      <point t="40" value="12.915090312914838"/>
      <point t="41" value="12.872677384599408"/>
      <point t="42" value="12.830509849006145"/>
      <point t="43" value="12.788702534909717"/>
      <point t="44" value="12.747366863134246"/>
      <point t="45" value="12.706610671430012"/>
      <point t="46" value="12.666538062882854"/>
      <point t="47" value="12.627249278416006"/>
      <point t="47.92023447269303" value="12.591869789061231"/>
      <point t="48" value="12.588839072819558"/>
      <point t="49" value="12.551126588348946"/>
      <point t="50" value="12.514002085275466"/>
      <point t="51" value="12.477554825835245"/>
      <point t="52" value="12.44186989609843"/>
      <point t="53" value="12.407028216117284"/>
      <point t="53.55630985300197" value="12.388038976309867"/>
      <point t="54" value="12.373107266099714"/>
      <point t="55" value="12.340201352036976"/>
      <point t="56" value="12.308423582101067"/>
      <point t="57" value="12.277882024734842"/>
      <point t="58" value="12.24867838396976"/>
      <point t="59" value="12.22090810061425"/>
      <point t="60" value="12.194660483748676"/>
      <point t="60.029598197254316" value="12.193907676386006"/>
      <point t="61" value="12.169709631865508"/>
      <point t="62" value="12.145790623039325"/>
      <point t="63" value="12.122982462997992"/>
      <point t="64" value="12.101358991704021"/>
      <point t="65" value="12.080988811032846"/>
      <point t="66" value="12.061935507782698"/>
      <point t="67" value="12.044257880660012"/>
      <point t="68" value="12.028010168158465"/>
      <point t="69" value="12.013242275513436"/>
      <point t="70" value="11.999999998944421"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 70 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 21.586851921684865" confirm="false" label="after 21.587 s (t = 21.587 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 16.710439365805907" confirm="false" label="after 16.71 s (t = 38.297 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 15.259018565511198" confirm="false" label="after 15.259 s (t = 53.556 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 16.44369014699803" confirm="false" label="after 16.444 s (t = 70 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 32.268025999168536" confirm="false" label="after 32.268 s (t = 32.268 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 15.652208473524496" confirm="false" label="after 15.652 s (t = 47.92 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.109363724561284" confirm="false" label="after 12.109 s (t = 60.03 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 9.970401802745684" confirm="false" label="after 9.9704 s (t = 70 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 70" confirm="false" label="after 70 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 70" confirm="false" label="after 70 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_A" label="Grade A in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.8870102244930282; LC1.ff = 2.4320794667727537; LC1.sp = 7; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_A" condition="true" label="hand over to grade A" x="0" y="120"/>
</chart>
