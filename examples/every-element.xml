<?xml version="1.0" encoding="UTF-8"?>
<!--
  every-element.xml: one of every element and attribute of the gradeflow chart format 1.0
  (docs/chart-format.md). It is a coverage sample for the schema, the loader and the round trip,
  not a process recipe. Structure:

    Idle (initial) -T_start-> Prepare (stepchange)
      Prepare -T_fast (priority 0)-> FastRamp (ramp)      \  alternative split / join
      Prepare -T_slow (priority 1)-> SlowTable (functiontable) /
    -> Fork -T_split-> parallel split:  A1 -> A2 -> A3   (3 steps)
                                         B1               (1 step)
       -T_join-> Outer (macro, level 1) > Middle (level 2) > Inner (level 3)
    Outer -T_outer_done-> Check -T_again (priority 0, loop)-> Idle
                                -T_finish (priority 1)-> Done
    Outer -T_abort (exception)-> Recover -T_recovered-> Idle
-->
<chart xmlns="urn:gradeflow:chart:1" version="1.0" name="every element"
       alternatives="priority" evolution="until-stable" max-iterations="50" scan-multiple="2">

  <metadata>
    Provenance is free-form; text, elements and foreign namespaces are kept verbatim.
    <generator name="hand-written" version="1"/>
    <problem xmlns="urn:example:problem">
      <plant kind="quadruple-tank">
        <tank id="1" area="28" unit="cm2"/>
        <tank id="2" area="32" unit="cm2"/>
        <note>nested <em>arbitrary</em> XML &amp; entities</note>
      </plant>
    </problem>
    <p:grades xmlns:p="urn:example:grades" p:from="A" p:to="B"/>
    <date>2024-05-01</date>
  </metadata>

  <variable name="cycles" type="int" initial="0"/>
  <variable name="ratio" type="real" initial="0.5"/>
  <variable name="armed" type="bool" initial="true"/>
  <variable name="spare"/>

  <!-- ================================================================ top level -->

  <step id="Idle" initial="true" label="Waiting for start" x="0" y="0">
    <action qualifier="N">lamp_idle</action>
    <action qualifier="S">armed = true; ratio = clamp(ratio, 0, 1);</action>
  </step>

  <transition id="T_start" from="Idle" to="Prepare" condition="start &amp;&amp; !alarm and armed"
              label="operator start" x="0" y="40"/>

  <stepchange id="Prepare" tag="u2" value="3.0" label="pump 2 to 3.0 V" x="0" y="80">
    <action qualifier="X">spare = u2 * 2</action>
  </stepchange>

  <!-- alternative split with priorities (lower number wins under alternatives="priority") -->
  <transition id="T_fast" from="Prepare" to="FastRamp" priority="0"
              condition="h1 &lt; 15 and Prepare.t &gt;= 2" x="-60" y="120"/>
  <transition id="T_slow" from="Prepare" to="SlowTable" priority="1"
              condition="Prepare.t &gt;= 2" x="60" y="120"/>

  <ramp id="FastRamp" tag="u1" target="2.62" duration="45"
        max-time="120" on-timeout="alarm" x="-60" y="160">
    <action qualifier="P">ratio = FastRamp.t / 45</action>
  </ramp>

  <functiontable id="SlowTable" tag="h1_sp" max-time="300" x="60" y="160">
    <point t="0" value="12.4"/>
    <point t="30" value="13.0"/>
    <point t="60" value="13.0"/>
    <point t="61" value="13.5"/>  <!-- times increase: a jump is a short steep segment -->
    <point t="90" value="14.1"/>
    <action qualifier="S">h2_sp = 12.7</action>
  </functiontable>

  <!-- alternative join into Fork -->
  <transition id="T_fast_done" from="FastRamp" to="Fork" condition="FastRamp.t &gt;= 45" x="-60" y="200"/>
  <transition id="T_slow_done" from="SlowTable" to="Fork" condition="SlowTable.t &gt;= 90" x="60" y="200"/>

  <step id="Fork" x="0" y="240"/>

  <!-- parallel split into branches of unequal length -->
  <transition id="T_split" from="Fork" to="A1 B1" x="0" y="280"/>

  <step id="A1" x="-60" y="320"><action qualifier="S">u1 = u1 + 0.1</action></step>
  <transition id="T_a1" from="A1" to="A2" condition="A1.t &gt; 1"/>
  <step id="A2" x="-60" y="400"/>
  <transition id="T_a2" from="A2" to="A3" condition="A2.t &gt; 1"/>
  <step id="A3" x="-60" y="480"/>

  <step id="B1" x="60" y="320"><action qualifier="S">u2 = u2 - 0.1</action></step>

  <!-- parallel join -->
  <transition id="T_join" from="A3 B1" to="Outer" condition="A3.x and B1.t &gt;= 3" x="0" y="520"/>

  <!-- macro step nested three deep -->
  <macrostep id="Outer" mode="semi" max-time="900" on-timeout="block" label="level 1" x="0" y="560">
    <action qualifier="S">cycles = cycles + 1</action>
    <action qualifier="A">u1 = 2.89; u2 = 3.0</action>

    <step id="O_enter" enter="true" x="0" y="0"/>
    <transition id="O_T1" from="O_enter" to="Middle"/>

    <macrostep id="Middle" mode="auto" label="level 2" x="0" y="40">
      <action qualifier="X">spare = Middle.n</action>

      <step id="M_enter" enter="true"/>
      <transition id="M_T1" from="M_enter" to="Inner" condition="M_enter.t &gt;= 1"/>

      <macrostep id="Inner" mode="manual" label="level 3" x="0" y="40">
        <action qualifier="A">alarm = 1</action>

        <step id="I_enter" enter="true">
          <action qualifier="P">h2_sp = if(h2 &gt; 14, 14, h2_sp)</action>
        </step>
        <transition id="I_T1" from="I_enter" to="I_exit" condition="I_enter.t &gt;= 5"/>
        <stepchange id="I_exit" exit="true" tag="h2_sp" value="min(13.0, h2_sp + 0.3)"/>
      </macrostep>

      <transition id="M_T2" from="Inner" to="M_exit"/>
      <!-- exception transition inside a macro step: aborts Inner -->
      <transition id="M_exc" from="Inner" to="M_exit" exception="true" condition="Inner.t &gt; 600"/>
      <step id="M_exit" exit="true"/>
    </macrostep>

    <transition id="O_T2" from="Middle" to="O_exit" confirm="false"
                condition="abs(h1 - h1_sp) &lt; 0.5"/>
    <ramp id="O_exit" exit="true" tag="u2" target="u2 + 0.05" duration="0"/>
  </macrostep>

  <transition id="T_outer_done" from="Outer" to="Check" condition="O_exit.t &gt;= 1" x="0" y="600"/>
  <transition id="T_abort" from="Outer" to="Recover" exception="true" condition="alarm || h1 &gt;= 19.5"
              label="abort on alarm or high level" x="120" y="600"/>

  <step id="Check" x="0" y="640"/>
  <!-- loop: T_again goes back to Idle, earlier in the chart -->
  <transition id="T_again" from="Check" to="Idle" priority="0" condition="cycles &lt; 3" x="-120" y="680"/>
  <transition id="T_finish" from="Check" to="Done" priority="1" confirm="false" x="0" y="680"/>
  <step id="Done" x="0" y="720" label="finished"/>

  <step id="Recover" max-time="30" on-timeout="block" x="120" y="640">
    <action qualifier="S">u1 = 0; u2 = 0</action>
    <action qualifier="X">cycles = 0</action>
  </step>
  <transition id="T_recovered" from="Recover" to="Idle" condition="not alarm ? Recover.t &gt; 10 : false"/>
</chart>
