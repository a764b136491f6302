<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade A to grade B" alternatives="priority">
  <metadata><grades from="A" to="B"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>9adf4f8ad9c5ebed</problem_hash><status>converged</status><cost>1.214797282</cost><max_terminal_residual>6.78606682e-09</max_terminal_residual><horizon>50</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-fixed</parameterization><made>2026-12-13T03:08:02Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"A","to":"B","horizon":50.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"fixed","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":1000,"staged":false,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams"}}</problem></metadata>
  <step id="Grade_A" initial="true" label="Grade A in production" x="0" y="0"/>
  <step id="Refused_x1" label="start refused: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="80"/>
  <step id="Refused_x2" label="start refused: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="80"/>
  <step id="Refused_LC1_mode" label="start refused: loop LC1 is not in automatic mode" x="480" y="80"/>
  <step id="Refused_LC2_mode" label="start refused: loop LC2 is not in automatic mode" x="640" y="80"/>
  <transition id="Start" from="Grade_A" to="Change" condition="abs(x1 - 7) &lt;= 0.21 and abs(x2 - 12) &lt;= 0.36 and LC1.mode &gt;= 0.5 and LC2.mode &gt;= 0.5" priority="0" label="start the change A to B: plant at grade A (x1 = 7 cm ± 0.21 cm, x2 = 12 cm ± 0.36 cm, LC1 in auto, LC2 in auto)" x="0" y="40"/>
  <transition id="Refuse_x1" from="Grade_A" to="Refused_x1" condition="not (abs(x1 - 7) &lt;= 0.21)" priority="1" confirm="false" label="refuse the start: x1 is not within 0.21 cm of grade A's 7 cm" x="160" y="40"/>
  <transition id="Refuse_x2" from="Grade_A" to="Refused_x2" condition="not (abs(x2 - 12) &lt;= 0.36)" priority="2" confirm="false" label="refuse the start: x2 is not within 0.36 cm of grade A's 12 cm" x="320" y="40"/>
  <transition id="Refuse_LC1_mode" from="Grade_A" to="Refused_LC1_mode" condition="not (LC1.mode &gt;= 0.5)" priority="3" confirm="false" label="refuse the start: loop LC1 is not in automatic mode" x="480" y="40"/>
  <transition id="Refuse_LC2_mode" from="Grade_A" to="Refused_LC2_mode" condition="not (LC2.mode &gt;= 0.5)" priority="4" confirm="false" label="refuse the start: loop LC2 is not in automatic mode" x="640" y="40"/>
  <macrostep id="Change" label="change A to B (50 s)" x="0" y="80">
    <action qualifier="A">LC1.sp = LC1.sp; LC1.ff = LC1.ff; LC2.sp = LC2.sp; LC2.ff = LC2.ff; LC1.mode = 1; LC2.mode = 1</action>
    <step id="Change_enter" enter="true" label="begin the change" x="0" y="0"/>
    <ramp id="u1_1" label="u1 to 0.41743 V, then ramp to 0.94217 V in 12.5 s" tag="LC2.ff" target="0.9421652715595006" duration="12.5" x="-240" y="80">
      <action qualifier="S">LC2.ff = 0.4174311591697816</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 1.7857 V in 12.5 s" tag="LC2.ff" target="1.7856900129411364" duration="12.5" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 3.0475 V in 12.5 s" tag="LC2.ff" target="3.0474815258958987" duration="12.5" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 4.7561 V in 12.5 s" tag="LC2.ff" target="4.756102983088573" duration="12.5" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade B's 2.6209 V" tag="LC2.ff" value="2.6209084827639537" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 5.4997 V, then ramp to 5.1475 V in 12.5 s" tag="LC1.ff" target="5.147467237622637" duration="12.5" x="-80" y="80">
      <action qualifier="S">LC1.ff = 5.49967473133</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 4.3134 V in 12.5 s" tag="LC1.ff" target="4.3134348884942355" duration="12.5" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.81 V in 12.5 s" tag="LC1.ff" target="2.809967987495981" duration="12.5" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 0.035072 V in 12.5 s" tag="LC1.ff" target="0.035072132886964084" duration="12.5" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade B's 3.0247 V" tag="LC1.ff" value="3.024674834878635" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 7 cm to 9 cm (53 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="7"/>
      <point t="1" value="6.922342228843975"/>
      <point t="2" value="6.855008923679611"/>
      <point t="3" value="6.797273407756123"/>
      <point t="4" value="6.748482485272954"/>
      <point t="5" value="6.708044226190763"/>
      <point t="6" value="6.675418634081559"/>
      <point t="7" value="6.650110360812717"/>
      <point t="8" value="6.631662911142126"/>
      <point t="9" value="6.619653954635695"/>
      <point t="10" value="6.613691475529967"/>
      <point t="11" value="6.613410567843491"/>
      <point t="12" value="6.618470733207392"/>
      <point t="12.5" value="6.622903413312169"/>
      <point t="13" value="6.628658899933083"/>
      <point t="14" value="6.644274905049834"/>
      <point t="15" value="6.665061023602379"/>
      <point t="16" value="6.690672992392941"/>
      <point t="17" value="6.720787264075124"/>
      <point t="18" value="6.755099280601616"/>
      <point t="19" value="6.79332194429703"/>
      <point t="20" value="6.835184254510915"/>
      <point t="21" value="6.8804300847413575"/>
      <point t="22" value="6.928817079963313"/>
      <point t="23" value="6.980115657632654"/>
      <point t="24" value="7.034108098835059"/>
      <point t="25" value="7.090587718469392"/>
      <point t="26" value="7.1499016485028"/>
      <point t="27" value="7.212331150120628"/>
      <point t="28" value="7.27758906976504"/>
      <point t="29" value="7.345401383533641"/>
      <point t="30" value="7.415506156119541"/>
      <point t="31" value="7.487652579494972"/>
      <point t="32" value="7.5616000847615705"/>
      <point t="33" value="7.637117517846604"/>
      <point t="34" value="7.7139823719886325"/>
      <point t="35" value="7.791980070355899"/>
      <point t="36" value="7.870903292968912"/>
      <point t="37" value="7.9505513426858005"/>
      <point t="37.5" value="7.990586122578745"/>
      <point t="38" value="8.030875664327324"/>
      <point t="39" value="8.112488741436831"/>
      <point t="40" value="8.195163122918604"/>
      <point t="41" value="8.278525126082416"/>
      <point t="42" value="8.362207730541908"/>
      <point t="43" value="8.445848913684294"/>
      <point t="44" value="8.529089962994059"/>
      <point t="45" value="8.611573735618434"/>
      <point t="46" value="8.692942829127645"/>
      <point t="47" value="8.772837623280063"/>
      <point t="48" value="8.850894140076152"/>
      <point t="49" value="8.926741656957663"/>
      <point t="50" value="8.99999999460969"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 9 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 12 cm (53 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="12.092329572133298"/>
      <point t="2" value="12.18015772903524"/>
      <point t="3" value="12.263591642656156"/>
      <point t="4" value="12.342737986842625"/>
      <point t="5" value="12.417702996053622"/>
      <point t="6" value="12.488592515580581"/>
      <point t="7" value="12.555512043396186"/>
      <point t="8" value="12.61856676371771"/>
      <point t="9" value="12.677861572350755"/>
      <point t="10" value="12.73350109386426"/>
      <point t="11" value="12.785589690642448"/>
      <point t="12" value="12.834231463862494"/>
      <point t="12.5" value="12.857292250264695"/>
      <point t="13" value="12.879382576150231"/>
      <point t="14" value="12.920277513722942"/>
      <point t="15" value="12.956915119712379"/>
      <point t="16" value="12.989443288176718"/>
      <point t="17" value="13.018009289977194"/>
      <point t="18" value="13.042759640484963"/>
      <point t="19" value="13.063839954454746"/>
      <point t="20" value="13.081394789693963"/>
      <point t="21" value="13.09556748131221"/>
      <point t="22" value="13.106499968540628"/>
      <point t="23" value="13.114332616247625"/>
      <point t="24" value="13.119204033396633"/>
      <point t="25" value="13.121250890748012"/>
      <point t="26" value="13.119792547129205"/>
      <point t="27" value="13.114188554193705"/>
      <point t="28" value="13.1046314431442"/>
      <point t="29" value="13.09130964590415"/>
      <point t="30" value="13.074407167769094"/>
      <point t="31" value="13.05410328907201"/>
      <point t="32" value="13.03057230052405"/>
      <point t="33" value="13.003983275000175"/>
      <point t="34" value="12.974499877965025"/>
      <point t="35" value="12.94228021768918"/>
      <point t="36" value="12.907476735107648"/>
      <point t="37" value="12.870236132756332"/>
      <point t="37.5" value="12.850746178093763"/>
      <point t="38" value="12.830308912999964"/>
      <point t="39" value="12.785518402151501"/>
      <point t="40" value="12.735680683040556"/>
      <point t="41" value="12.680997253742138"/>
      <point t="42" value="12.621661189182419"/>
      <point t="43" value="12.557857258888651"/>
      <point t="44" value="12.489762093850416"/>
      <point t="45" value="12.417544395077067"/>
      <point t="46" value="12.341365176655863"/>
      <point t="47" value="12.261378035696724"/>
      <point t="48" value="12.177729443267983"/>
      <point t="49" value="12.090559049955385"/>
      <point t="50" value="12.000000000593419"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 12 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 50 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 12.5 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 25 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 37.5 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 50 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 12.5 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 25 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 37.5 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 12.5" confirm="false" label="after 12.5 s (t = 50 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 50" confirm="false" label="after 50 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 50" confirm="false" label="after 50 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_B" label="Grade B in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 2.6209084827639537; LC1.ff = 3.024674834878635; LC1.sp = 9; LC2.sp = 12</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_B" condition="true" label="hand over to grade B" x="0" y="120"/>
</chart>
