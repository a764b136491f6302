<?xml version="1.0" encoding="UTF-8"?>
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="quadtank: grade B to grade C" alternatives="priority">
  <metadata><grades from="B" to="C"/><generator>gradeflow-optimizer 0.1.0</generator><problem_hash>a5b14ca2589ec11a</problem_hash><status>converged</status><cost>0.8658259635</cost><max_terminal_residual>1.051277287e-08</max_terminal_residual><horizon>100</horizon><plant>quadtank</plant><plant_config>thesis-ch3</plant_config><dcs>quadtank</dcs><parameterization>pwl-4-free</parameterization><made>2026-12-13T09:42:37Z</made><problem format="json">{"plant":"quadtank","config":"thesis-ch3","from":"B","to":"C","horizon":100.0,"cost":{"R":[],"Q":[],"scale":0.005},"terminal":{"states":[],"tolerance":1e-06},"parameterization":{"order":1,"segments":4,"times":"free","continuous":true,"min":null,"max":null,"min_segment":1.0,"switching":"per-control","continuity_constraints":false,"u0":"free"},"controls":{},"algorithm":"slsqp","max_evaluations":2000,"staged":true,"multistart":{"count":0,"seed":1},"start":{},"integration":{"rtol":1e-10,"atol":1e-10,"method":"adams","sensitivities":"augmented"}}</problem></metadata>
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
    <ramp id="u1_1" label="u1 to 5.0865 V, then ramp to 4.7444 V in 33.618 s" tag="LC2.ff" target="4.744428068764105" duration="33.618476912714016" x="-240" y="80">
      <action qualifier="S">LC2.ff = 5.0864964461514655</action>
    </ramp>
    <ramp id="u1_2" label="ramp u1 to 3.9354 V in 27.378 s" tag="LC2.ff" target="3.9354350889957685" duration="27.377675055430977" x="-240" y="160"/>
    <ramp id="u1_3" label="ramp u1 to 2.7023 V in 21.861 s" tag="LC2.ff" target="2.702317569100334" duration="21.861350147456612" x="-240" y="240"/>
    <ramp id="u1_4" label="ramp u1 to 1.0819 V in 17.142 s" tag="LC2.ff" target="1.081937259497414" duration="17.142497884398395" x="-240" y="320"/>
    <stepchange id="u1_end" label="u1 feedforward of LC2 at grade C's 3.2776 V" tag="LC2.ff" value="3.2775659604399365" x="-240" y="400"/>
    <ramp id="u2_1" label="u2 to 2.0788 V, then ramp to 1.8481 V in 60.38 s" tag="LC1.ff" target="1.848055738536467" duration="60.380237594961564" x="-80" y="80">
      <action qualifier="S">LC1.ff = 2.0788394925702476</action>
    </ramp>
    <ramp id="u2_2" label="ramp u2 to 1.9806 V in 17.03 s" tag="LC1.ff" target="1.9805600440877633" duration="17.02962297621027" x="-80" y="160"/>
    <ramp id="u2_3" label="ramp u2 to 2.3644 V in 12.233 s" tag="LC1.ff" target="2.3643721235988115" duration="12.232654189833681" x="-80" y="240"/>
    <ramp id="u2_4" label="ramp u2 to 3.0361 V in 10.357 s" tag="LC1.ff" target="3.036073920196079" duration="10.357485238994485" x="-80" y="320"/>
    <stepchange id="u2_end" label="u2 feedforward of LC1 at grade C's 2.2723 V" tag="LC1.ff" value="2.2723297910185254" x="-80" y="400"/>
    <functiontable id="SP_x1" label="x1 setpoint of LC1 (predicted) from 9 cm to 7 cm (107 points)" tag="LC1.sp" x="80" y="80">
      <point t="0" value="9"/>
      <point t="1" value="9.081033176085558"/>
      <point t="2" value="9.158302969630883"/>
      <point t="3" value="9.231910842999769"/>
      <point t="4" value="9.301955431534763"/>
      <point t="5" value="9.36853267485731"/>
      <point t="6" value="9.431735938099541"/>
      <point t="7" value="9.49165612374094"/>
      <point t="8" value="9.548381774758779"/>
      <point t="9" value="9.601999170034698"/>
      <point t="10" value="9.652592412754613"/>
      <point t="11" value="9.700243512256744"/>
      <point t="12" value="9.745032460190599"/>
      <point t="13" value="9.787037301288764"/>
      <point t="14" value="9.826334199278985"/>
      <point t="15" value="9.862997498381263"/>
      <point t="16" value="9.897099780748883"/>
      <point t="17" value="9.928711920210414"/>
      <point t="18" value="9.95790313262823"/>
      <point t="19" value="9.984741023166354"/>
      <point t="20" value="10.009291630669246"/>
      <point t="21" value="10.03161946951441"/>
      <point t="22" value="10.051787569103892"/>
      <point t="23" value="10.069857511014561"/>
      <point t="24" value="10.085889464294624"/>
      <point t="25" value="10.09994221898057"/>
      <point t="26" value="10.112073217753911"/>
      <point t="27" value="10.122338586146288"/>
      <point t="28" value="10.13079316147264"/>
      <point t="29" value="10.137490520305729"/>
      <point t="30" value="10.142483004725804"/>
      <point t="31" value="10.145821747761877"/>
      <point t="32" value="10.147556697689177"/>
      <point t="33" value="10.147736641238218"/>
      <point t="33.618476912714016" value="10.147090520347044"/>
      <point t="34" value="10.146361893405528"/>
      <point t="35" value="10.143003980373962"/>
      <point t="36" value="10.137594539754884"/>
      <point t="37" value="10.130189063446679"/>
      <point t="38" value="10.120841809001817"/>
      <point t="39" value="10.109605827495812"/>
      <point t="40" value="10.096532989369292"/>
      <point t="41" value="10.081674010137128"/>
      <point t="42" value="10.065078475112484"/>
      <point t="43" value="10.046794863373185"/>
      <point t="44" value="10.02687057103597"/>
      <point t="45" value="10.005351933834552"/>
      <point t="46" value="9.982284249180955"/>
      <point t="47" value="9.957711797579428"/>
      <point t="48" value="9.931677863606751"/>
      <point t="49" value="9.904224756295434"/>
      <point t="50" value="9.875393829237"/>
      <point t="51" value="9.845225500059339"/>
      <point t="52" value="9.813759269681599"/>
      <point t="53" value="9.781033741069"/>
      <point t="54" value="9.747086637749517"/>
      <point t="55" value="9.711954821888575"/>
      <point t="56" value="9.675674312085052"/>
      <point t="57" value="9.638280300923594"/>
      <point t="58" value="9.59980717215243"/>
      <point t="59" value="9.5602885176146"/>
      <point t="60" value="9.519757153884717"/>
      <point t="60.380237594961564" value="9.504086560015997"/>
      <point t="60.99615196814499" value="9.478408072317436"/>
      <point t="61" value="9.478246512104826"/>
      <point t="62" value="9.435355687810366"/>
      <point t="63" value="9.390713685333667"/>
      <point t="64" value="9.344398491522734"/>
      <point t="65" value="9.296485760804593"/>
      <point t="66" value="9.247048849223868"/>
      <point t="67" value="9.196158849935257"/>
      <point t="68" value="9.143884630463889"/>
      <point t="69" value="9.09029287195001"/>
      <point t="70" value="9.035448109857555"/>
      <point t="71" value="8.979412776152182"/>
      <point t="72" value="8.922247242763023"/>
      <point t="73" value="8.864009866191507"/>
      <point t="74" value="8.804757033141856"/>
      <point t="75" value="8.744543207006945"/>
      <point t="76" value="8.683420975056224"/>
      <point t="77" value="8.621441096191186"/>
      <point t="77.40986057117183" value="8.59580162079646"/>
      <point t="78" value="8.558655064104245"/>
      <point t="79" value="8.49515109902491"/>
      <point t="80" value="8.431043456460493"/>
      <point t="81" value="8.366441496068326"/>
      <point t="82" value="8.301448903859423"/>
      <point t="82.8575021156016" value="8.245481088403304"/>
      <point t="83" value="8.236150780381505"/>
      <point t="84" value="8.16984805945321"/>
      <point t="85" value="8.102178896462148"/>
      <point t="86" value="8.033250193452687"/>
      <point t="87" value="7.963163645515706"/>
      <point t="88" value="7.892015911363907"/>
      <point t="89" value="7.8198987899473185"/>
      <point t="89.64251476100551" value="7.773091640032269"/>
      <point t="90" value="7.746900171156594"/>
      <point t="91" value="7.673141751044498"/>
      <point t="92" value="7.598792742694992"/>
      <point t="93" value="7.524015511811723"/>
      <point t="94" value="7.448961353956988"/>
      <point t="95" value="7.373770869866374"/>
      <point t="96" value="7.298574378260131"/>
      <point t="97" value="7.223492357028367"/>
      <point t="98" value="7.148635902751203"/>
      <point t="99" value="7.074107199859461"/>
      <point t="100" value="6.999999994700523"/>
    </functiontable>
    <step id="SP_x1_end" label="LC1.sp at 7 cm" x="80" y="160"/>
    <functiontable id="SP_x2" label="x2 setpoint of LC2 (predicted) from 12 cm to 14 cm (107 points)" tag="LC2.sp" x="240" y="80">
      <point t="0" value="12"/>
      <point t="1" value="11.97237418949061"/>
      <point t="2" value="11.947750043428808"/>
      <point t="3" value="11.925994064048085"/>
      <point t="4" value="11.906980056119835"/>
      <point t="5" value="11.89058850491674"/>
      <point t="6" value="11.876706029218507"/>
      <point t="7" value="11.865224897794283"/>
      <point t="8" value="11.856042601587419"/>
      <point t="9" value="11.849061472341674"/>
      <point t="10" value="11.844188341124255"/>
      <point t="11" value="11.84133423231426"/>
      <point t="12" value="11.84041408685559"/>
      <point t="13" value="11.841346512110915"/>
      <point t="14" value="11.844053554728172"/>
      <point t="15" value="11.848460493646472"/>
      <point t="16" value="11.854495650978903"/>
      <point t="17" value="11.862090218691105"/>
      <point t="18" value="11.871178099325707"/>
      <point t="19" value="11.88169575920411"/>
      <point t="20" value="11.89358209324407"/>
      <point t="21" value="11.906778299310798"/>
      <point t="22" value="11.921227761519534"/>
      <point t="23" value="11.936875942940299"/>
      <point t="24" value="11.953670284670759"/>
      <point t="25" value="11.971560111262004"/>
      <point t="26" value="11.990496543654979"/>
      <point t="27" value="12.010432417130296"/>
      <point t="28" value="12.031322203428411"/>
      <point t="29" value="12.053121938799773"/>
      <point t="30" value="12.07578915664878"/>
      <point t="31" value="12.099282822483568"/>
      <point t="32" value="12.123563273551698"/>
      <point t="33" value="12.148592162875717"/>
      <point t="33.618476912714016" value="12.164430291063143"/>
      <point t="34" value="12.174332246063623"/>
      <point t="35" value="12.20074066220433"/>
      <point t="36" value="12.227766736990796"/>
      <point t="37" value="12.25536083343733"/>
      <point t="38" value="12.2834749568016"/>
      <point t="39" value="12.312062680861578"/>
      <point t="40" value="12.341079081425328"/>
      <point t="41" value="12.370480671652908"/>
      <point t="42" value="12.400225341407443"/>
      <point t="43" value="12.430272299870836"/>
      <point t="44" value="12.460582021207177"/>
      <point t="45" value="12.491116193269223"/>
      <point t="46" value="12.521837668643983"/>
      <point t="47" value="12.55271041855624"/>
      <point t="48" value="12.583699488673474"/>
      <point t="49" value="12.614770957621039"/>
      <point t="50" value="12.64589189688556"/>
      <point t="51" value="12.67703033336292"/>
      <point t="52" value="12.708155212949379"/>
      <point t="53" value="12.739236366499279"/>
      <point t="54" value="12.77024447686536"/>
      <point t="55" value="12.801151047719413"/>
      <point t="56" value="12.831928373715467"/>
      <point t="57" value="12.862549511865266"/>
      <point t="58" value="12.892988254441994"/>
      <point t="59" value="12.923219102688723"/>
      <point t="60" value="12.953217242112624"/>
      <point t="60.380237594961564" value="12.964557547886894"/>
      <point t="60.99615196814499" value="12.98291232415911"/>
      <point t="61" value="12.98302709501787"/>
      <point t="62" value="13.012882381567868"/>
      <point t="63" value="13.042763881259665"/>
      <point t="64" value="13.072623938464492"/>
      <point t="65" value="13.102416023673234"/>
      <point t="66" value="13.132094684586713"/>
      <point t="67" value="13.16161550037336"/>
      <point t="68" value="13.190935037834318"/>
      <point t="69" value="13.220010808986093"/>
      <point t="70" value="13.248801230479783"/>
      <point t="71" value="13.27726558464824"/>
      <point t="72" value="13.305363982023968"/>
      <point t="73" value="13.33305732524145"/>
      <point t="74" value="13.360307274258615"/>
      <point t="75" value="13.387076212797952"/>
      <point t="76" value="13.413327215926152"/>
      <point t="77" value="13.43902401869911"/>
      <point t="77.40986057117183" value="13.449387712241764"/>
      <point t="78" value="13.464257445504987"/>
      <point t="79" value="13.489527956450884"/>
      <point t="80" value="13.514854590618397"/>
      <point t="81" value="13.540195816844879"/>
      <point t="82" value="13.56551072134855"/>
      <point t="82.8575021156016" value="13.587166737856927"/>
      <point t="83" value="13.590758963492547"/>
      <point t="84" value="13.61589274477608"/>
      <point t="85" value="13.640843903521542"/>
      <point t="86" value="13.665541730067623"/>
      <point t="87" value="13.689916329737958"/>
      <point t="88" value="13.713898547201095"/>
      <point t="89" value="13.737419891233401"/>
      <point t="89.64251476100551" value="13.752257930236672"/>
      <point t="90" value="13.7604783517111"/>
      <point t="91" value="13.783755649534385"/>
      <point t="92" value="13.807387583690884"/>
      <point t="93" value="13.831296843691199"/>
      <point t="94" value="13.855406540516054"/>
      <point t="95" value="13.879640124461432"/>
      <point t="96" value="13.903921300825921"/>
      <point t="97" value="13.928173942876597"/>
      <point t="98" value="13.952322001822813"/>
      <point t="99" value="13.976289413398542"/>
      <point t="100" value="14.000000000093468"/>
    </functiontable>
    <step id="SP_x2_end" label="LC2.sp at 14 cm" x="240" y="160"/>
    <step id="Change_exit" exit="true" label="trajectory done (t = 100 s)" x="0" y="480"/>
    <transition id="Change_split" from="Change_enter" to="u1_1 u2_1 SP_x1 SP_x2" condition="true" confirm="false" label="start every control and setpoint track" x="0" y="40"/>
    <transition id="u1_1_done" from="u1_1" to="u1_2" condition="u1_1.t &gt;= 33.618476912714016" confirm="false" label="after 33.618 s (t = 33.618 s)" x="-240" y="120"/>
    <transition id="u1_2_done" from="u1_2" to="u1_3" condition="u1_2.t &gt;= 27.377675055430977" confirm="false" label="after 27.378 s (t = 60.996 s)" x="-240" y="200"/>
    <transition id="u1_3_done" from="u1_3" to="u1_4" condition="u1_3.t &gt;= 21.861350147456612" confirm="false" label="after 21.861 s (t = 82.858 s)" x="-240" y="280"/>
    <transition id="u1_4_done" from="u1_4" to="u1_end" condition="u1_4.t &gt;= 17.142497884398395" confirm="false" label="after 17.142 s (t = 100 s)" x="-240" y="360"/>
    <transition id="u2_1_done" from="u2_1" to="u2_2" condition="u2_1.t &gt;= 60.380237594961564" confirm="false" label="after 60.38 s (t = 60.38 s)" x="-80" y="120"/>
    <transition id="u2_2_done" from="u2_2" to="u2_3" condition="u2_2.t &gt;= 17.02962297621027" confirm="false" label="after 17.03 s (t = 77.41 s)" x="-80" y="200"/>
    <transition id="u2_3_done" from="u2_3" to="u2_4" condition="u2_3.t &gt;= 12.232654189833681" confirm="false" label="after 12.233 s (t = 89.643 s)" x="-80" y="280"/>
    <transition id="u2_4_done" from="u2_4" to="u2_end" condition="u2_4.t &gt;= 10.357485238994485" confirm="false" label="after 10.357 s (t = 100 s)" x="-80" y="360"/>
    <transition id="SP_x1_done" from="SP_x1" to="SP_x1_end" condition="SP_x1.t &gt;= 100" confirm="false" label="after 100 s" x="80" y="120"/>
    <transition id="SP_x2_done" from="SP_x2" to="SP_x2_end" condition="SP_x2.t &gt;= 100" confirm="false" label="after 100 s" x="240" y="120"/>
    <transition id="Change_join" from="u1_end u2_end SP_x1_end SP_x2_end" to="Change_exit" condition="true" confirm="false" label="every track is done" x="0" y="440"/>
  </macrostep>
  <step id="Grade_C" label="Grade C in production" x="0" y="160">
    <action qualifier="S">LC2.ff = 3.2775659604399365; LC1.ff = 2.2723297910185254; LC1.sp = 7; LC2.sp = 14</action>
  </step>
  <transition id="Hand_over" from="Change" to="Grade_C" condition="true" label="hand over to grade C" x="0" y="120"/>
</chart>
