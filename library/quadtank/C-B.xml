<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade C to grade B" alternatives="priority">
  <metadata><grades from="C" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>5491a4803aac497d</problem_hash><status>converged</status><cost>0.685381901</cost><max_terminal_residual>1.284893969e-09</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"C","to":"B","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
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
    <ramp id="u1_1" label="u1 to 1.246 V, then ramp to 1.2809 V in 25 s" tag="LC2.ff" target="1.280900409410286" duration="25" x="-240" y="80">
      <action qualifier="S">LC2.ff = 1.2460199727929833</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.5634 V in 25 s" tag="LC2.ff" target="1.5634474054124032" duration="25" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.4477 V in 25 s" tag="LC2.ff" target="2.4477280921359506" duration="25" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.287 V in 25 s" tag="LC2.ff" target="4.286963713372472" duration="25" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 3.3275 V, then ramp to 3.5399 V in 25 s" tag="LC1.ff" target="3.539856060151889" duration="25" x="-80" y="80">
      <action qualifier="S">LC1.ff = 3.327476867632268</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 3.62 V in 25 s" tag="LC1.ff" target="3.6200204535716454" duration="25" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 3.3472 V in 25 s" tag="LC1.ff" target="3.347234231546884" duration="25" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 2.1063 V in 25 s" tag="LC1.ff" target="2.106258920730706" duration="25" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (101 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.9338321558898945"/>
      <point t="2" value="6.871890123070237"/>
      <point t="3" value="6.813983748691629"/>
      <point t="4" value="6.759933569505386"/>
      <point t="5" value="6.709569904045918"/>
      <point t="6" value="6.662732061995003"/>
      <point t="7" value="6.619267651486474"/>
      <point t="8" value="6.5790319681029565"/>
      <point t="9" value="6.541887453231836"/>
      <point t="10" value="6.5077032110431485"/>
      <point t="11" value="6.476354575607489"/>
      <point t="12" value="6.4477227208737915"/>
      <point t="13" value="6.421694307742946"/>
      <point t="14" value="6.398161163122077"/>
      <point t="15" value="6.3770199873520745"/>
      <point t="16" value="6.3581720855186274"/>
      <point t="17" value="6.341523120752955"/>
      <point t="18" value="6.326982886402696"/>
      <point t="19" value="6.314465094595704"/>
      <point t="20" value="6.303887180798848"/>
      <point t="21" value="6.295170120618803"/>
      <point t="22" value="6.288238259363103"/>
      <point t="23" value="6.283019152678323"/>
      <point t="24" value="6.279443415759404"/>
      <point t="25" value="6.277444583359759"/>
      <point t="26" value="6.277122486181886"/>
      <point t="27" value="6.278567377837817"/>
      <point t="28" value="6.281703093140651"/>
      <point t="29" value="6.28645674412076"/>
      <point t="30" value="6.292758570591436"/>
      <point t="31" value="6.3005417992079735"/>
      <point t="32" value="6.3097425092329935"/>
      <point t="33" value="6.320299505338062"/>
      <point t="34" value="6.332154196980255"/>
      <point t="35" value="6.3452504836948185"/>
      <point t="36" value="6.359534646072086"/>
      <point t="37" value="6.3749552418327475"/>
      <point t="38" value="6.391463007032374"/>
      <point t="39" value="6.409010761851949"/>
      <point t="40" value="6.4275533205901265"/>
      <point t="41" value="6.447047406058024"/>
      <point t="42" value="6.467451567759378"/>
      <point t="43" value="6.488726103645029"/>
      <point t="44" value="6.510832985635166"/>
      <point t="45" value="6.533735788250356"/>
      <point t="46" value="6.557399620554937"/>
      <point t="47" value="6.581791060958237"/>
      <point t="48" value="6.60687809498043"/>
      <point t="49" value="6.63263005598593"/>
      <point t="50" value="6.65901756804296"/>
      <point t="51" value="6.686409893490229"/>
      <point t="52" value="6.71514821166428"/>
      <point t="53" value="6.745164228720628"/>
      <point t="54" value="6.7763925660961"/>
      <point t="55" value="6.808770629868655"/>
      <point t="56" value="6.84223848719491"/>
      <point t="57" value="6.876738747708221"/>
      <point t="58" value="6.912216450643545"/>
      <point t="59" value="6.948618957202868"/>
      <point t="60" value="6.985895848153014"/>
      <point t="61" value="7.0239988261233215"/>
      <point t="62" value="7.062881622278067"/>
      <point t="63" value="7.1024999074372115"/>
      <point t="64" value="7.142811207307378"/>
      <point t="65" value="7.183774821595581"/>
      <point t="66" value="7.225351747007702"/>
      <point t="67" value="7.267504603620014"/>
      <point t="68" value="7.310197564680864"/>
      <point t="69" value="7.353396289669076"/>
      <point t="70" value="7.397067860413243"/>
      <point t="71" value="7.441180720155117"/>
      <point t="72" value="7.4857046154699365"/>
      <point t="73" value="7.530610540712235"/>
      <point t="74" value="7.575870685063335"/>
      <point t="75" value="7.621458381998431"/>
      <point t="76" value="7.667974171781468"/>
      <point t="77" value="7.7159551765862116"/>
      <point t="78" value="7.7652839723853875"/>
      <point t="79" value="7.815847648022876"/>
      <point t="80" value="7.867537562487393"/>
      <point t="81" value="7.920249115847064"/>
      <point t="82" value="7.973881531582"/>
      <point t="83" value="8.02833765058025"/>
      <point t="84" value="8.083523735890747"/>
      <point t="85" value="8.1393492875278"/>
      <point t="86" value="8.195726866489656"/>
      <point t="87" value="8.252571927799336"/>
      <point t="88" value="8.309802661611847"/>
      <point t="89" value="8.367339841961325"/>
      <point t="90" value="8.425106682681626"/>
      <point t="91" value="8.483028699876632"/>
      <point t="92" value="8.541033580832098"/>
      <point t="93" value="8.599051058551613"/>
      <point t="94" value="8.65701279174732"/>
      <point t="95" value="8.714852249732274"/>
      <point t="96" value="8.772504601887892"/>
      <point t="97" value="8.829906611517506"/>
      <point t="98" value="8.886996533479692"/>
      <point t="99" value="8.943714015113297"/>
      <point t="100" value="9.00000000075411"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 14 cm to 12 cm (101 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="14"/>
      <point t="1" value="14.031544999364218"/>
      <point t="2" value="14.061112511176871"/>
      <point t="3" value="14.088735177597258"/>
      <point t="4" value="14.114445373629637"/>
      <point t="5" value="14.138275216666242"/>
      <point t="6" value="14.160256575575113"/>
      <point t="7" value="14.180421079344644"/>
      <point t="8" value="14.198800125301595"/>
      <point t="9" value="14.215424886915342"/>
      <point t="10" value="14.230326321202787"/>
      <point t="11" value="14.2435351757457"/>
      <point t="12" value="14.255081995331913"/>
      <point t="13" value="14.264997128230412"/>
      <point t="14" value="14.273310732109781"/>
      <point t="15" value="14.280052779608473"/>
      <point t="16" value="14.28525306356492"/>
      <point t="17" value="14.288941201914419"/>
      <point t="18" value="14.291146642259367"/>
      <point t="19" value="14.291898666118685"/>
      <point t="20" value="14.29122639286174"/>
      <point t="21" value="14.289158783331729"/>
      <point t="22" value="14.285724643162812"/>
      <point t="23" value="14.280952625794997"/>
      <point t="24" value="14.274871235190345"/>
      <point t="25" value="14.26750882825391"/>
      <point t="26" value="14.25881429123841"/>
      <point t="27" value="14.248745295488147"/>
      <point t="28" value="14.237343131431814"/>
      <point t="29" value="14.224648907847705"/>
      <point t="30" value="14.210703545933356"/>
      <point t="31" value="14.195547773023234"/>
      <point t="32" value="14.179222115590717"/>
      <point t="33" value="14.161766891601292"/>
      <point t="34" value="14.143222202203436"/>
      <point t="35" value="14.123627922802605"/>
      <point t="36" value="14.103023693524797"/>
      <point t="37" value="14.08144890911446"/>
      <point t="38" value="14.058942708267267"/>
      <point t="39" value="14.035543962443391"/>
      <point t="40" value="14.011291264218356"/>
      <point t="41" value="13.986222915155516"/>
      <point t="42" value="13.960376913275212"/>
      <point t="43" value="13.933790940176124"/>
      <point t="44" value="13.90650234779347"/>
      <point t="45" value="13.878548144906391"/>
      <point t="46" value="13.849964983390796"/>
      <point t="47" value="13.82078914431279"/>
      <point t="48" value="13.791056523857224"/>
      <point t="49" value="13.760802619182243"/>
      <point t="50" value="13.730062514242025"/>
      <point t="51" value="13.698659618117098"/>
      <point t="52" value="13.666442634008755"/>
      <point t="53" value="13.633483489747725"/>
      <point t="54" value="13.599853018730133"/>
      <point t="55" value="13.565620888966265"/>
      <point t="56" value="13.530855535435428"/>
      <point t="57" value="13.495624094729852"/>
      <point t="58" value="13.459992343040158"/>
      <point t="59" value="13.424024637775103"/>
      <point t="60" value="13.387783863338365"/>
      <point t="61" value="13.351331381325235"/>
      <point t="62" value="13.314726985210308"/>
      <point t="63" value="13.278028860007469"/>
      <point t="64" value="13.241293546993289"/>
      <point t="65" value="13.204575913562797"/>
      <point t="66" value="13.167929128546001"/>
      <point t="67" value="13.131404642545506"/>
      <point t="68" value="13.095052173519488"/>
      <point t="69" value="13.058919697531062"/>
      <point t="70" value="13.023053444471815"/>
      <point t="71" value="12.987497898634281"/>
      <point t="72" value="12.952295804015607"/>
      <point t="73" value="12.917488173781809"/>
      <point t="74" value="12.883114303972578"/>
      <point t="75" value="12.849211791072802"/>
      <point t="76" value="12.815230716776984"/>
      <point t="77" value="12.780664344035028"/>
      <point t="78" value="12.74561067182326"/>
      <point t="79" value="12.710163551221736"/>
      <point t="80" value="12.674412692223298"/>
      <point t="81" value="12.638443690447257"/>
      <point t="82" value="12.602338071558393"/>
      <point t="83" value="12.56617335156126"/>
      <point t="84" value="12.530023111243507"/>
      <point t="85" value="12.493957082866304"/>
      <point t="86" value="12.458041247042583"/>
      <point t="87" value="12.42233793853981"/>
      <point t="88" value="12.38690595885172"/>
      <point t="89" value="12.351800694071322"/>
      <point t="90" value="12.317074236840599"/>
      <point t="91" value="12.282775510806351"/>
      <point t="92" value="12.248950396339898"/>
      <point t="93" value="12.215641857119122"/>
      <point t="94" value="12.182890066064218"/>
      <point t="95" value="12.150732529753094"/>
      <point t="96" value="12.119204211144702"/>
      <point t="97" value="12.088337650005947"/>
      <point t="98" value="12.058163080261972"/>
      <point t="99" value="12.028708543761407"/>
      <point t="100" value="12.000000001151214"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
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
  <step id="Grade_B" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
