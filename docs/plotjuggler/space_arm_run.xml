<?xml version='1.0' encoding='UTF-8'?>
<!-- PlotJuggler layout for a run folder's run.mcap (bench::mcap_export).
     Load the data first (File > Load data > run.mcap, all four topics), then this layout
     (File > Load layout): the funnels' lower sides are custom series computed from the data.
     Tab 'q errors': q~_i with the q funnel's half-width +alpha_q and -alpha_q (the side of the
     funnel opposite the initial error is delta*alpha_q). A law without a q funnel (traditional
     PPC) has no alpha_q values: PlotJuggler then names those curves missing.
     Times are relative to the first message (lockstep: simulated time; real time: CLOCK_MONOTONIC). -->
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab tab_name="q errors" containers="1">
   <Container>
    <DockSplitter orientation="-" count="3" sizes="0.333333;0.333333;0.333333">
     <DockSplitter orientation="|" count="2" sizes="0.5;0.5">
      <DockArea name="q1 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[0]" color="#1f77b4"/>
        <curve name="/controller/step/alpha_q[0]" color="#888888"/>
        <curve name="q1_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
      <DockArea name="q2 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[1]" color="#d62728"/>
        <curve name="/controller/step/alpha_q[1]" color="#888888"/>
        <curve name="q2_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
     </DockSplitter>
     <DockSplitter orientation="|" count="2" sizes="0.5;0.5">
      <DockArea name="q3 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[2]" color="#1ac938"/>
        <curve name="/controller/step/alpha_q[2]" color="#888888"/>
        <curve name="q3_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
      <DockArea name="q4 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[3]" color="#ff7f0e"/>
        <curve name="/controller/step/alpha_q[3]" color="#888888"/>
        <curve name="q4_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
     </DockSplitter>
     <DockSplitter orientation="|" count="2" sizes="0.5;0.5">
      <DockArea name="q5 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[4]" color="#9467bd"/>
        <curve name="/controller/step/alpha_q[4]" color="#888888"/>
        <curve name="q5_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
      <DockArea name="q6 error and funnel, rad">
       <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
        <range left="0.000000" right="40.000000" bottom="-1.400000" top="1.400000"/>
        <limitY/>
        <curve name="/controller/step/q_err[5]" color="#17becf"/>
        <curve name="/controller/step/alpha_q[5]" color="#888888"/>
        <curve name="q6_funnel_lower" color="#888888"/>
       </plot>
      </DockArea>
     </DockSplitter>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab tab_name="torques" containers="1">
   <Container>
    <DockSplitter orientation="-" count="3" sizes="0.4;0.4;0.2">
     <DockArea name="commanded joint torque tau, N m">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="40.000000" bottom="-16.000000" top="16.000000"/>
       <limitY/>
       <curve name="/controller/step/tau[0]" color="#1f77b4"/>
       <curve name="/controller/step/tau[1]" color="#d62728"/>
       <curve name="/controller/step/tau[2]" color="#1ac938"/>
       <curve name="/controller/step/tau[3]" color="#ff7f0e"/>
       <curve name="/controller/step/tau[4]" color="#9467bd"/>
       <curve name="/controller/step/tau[5]" color="#17becf"/>
      </plot>
     </DockArea>
     <DockArea name="applied joint torque (controller + disturbance), N m">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="40.000000" bottom="-16.000000" top="16.000000"/>
       <limitY/>
       <curve name="/plant/applied/joint_torque[0]" color="#1f77b4"/>
       <curve name="/plant/applied/joint_torque[1]" color="#d62728"/>
       <curve name="/plant/applied/joint_torque[2]" color="#1ac938"/>
       <curve name="/plant/applied/joint_torque[3]" color="#ff7f0e"/>
       <curve name="/plant/applied/joint_torque[4]" color="#9467bd"/>
       <curve name="/plant/applied/joint_torque[5]" color="#17becf"/>
      </plot>
     </DockArea>
     <DockArea name="torque on the base (attitude PD + disturbance), N m">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="40.000000" bottom="-1.000000" top="1.000000"/>
       <limitY/>
       <curve name="/plant/applied/base_torque[0]" color="#1f77b4"/>
       <curve name="/plant/applied/base_torque[1]" color="#d62728"/>
       <curve name="/plant/applied/base_torque[2]" color="#1ac938"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <Tab tab_name="latency" containers="1">
   <Container>
    <DockSplitter orientation="-" count="3" sizes="0.4;0.4;0.2">
     <DockArea name="round trip (sample published to torque taken), ns">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="40.000000" bottom="0.000000" top="1000000.000000"/>
       <limitY/>
       <curve name="/timing/round_trip_ns" color="#1f77b4"/>
      </plot>
     </DockArea>
     <DockArea name="compute and one-way latencies, ns">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range left="0.000000" right="40.000000" bottom="0.000000" top="500000.000000"/>
       <limitY/>
       <curve name="/timing/compute_ns" color="#d62728"/>
       <curve name="/timing/sensor_one_way_ns" color="#1ac938"/>
       <curve name="/timing/torque_one_way_ns" color="#ff7f0e"/>
      </plot>
     </DockArea>
     <DockArea name="missed / stalled cycles">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Steps">
       <range left="0.000000" right="40.000000" bottom="-0.100000" top="1.100000"/>
       <limitY/>
       <curve name="/timing/missed" color="#d62728"/>
       <curve name="/timing/stalled" color="#9467bd"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <!-- the lower side of each q funnel: -alpha_q -->
 <customMathEquations>
  <snippet name="q1_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[0]</linked_source>
  </snippet>
  <snippet name="q2_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[1]</linked_source>
  </snippet>
  <snippet name="q3_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[2]</linked_source>
  </snippet>
  <snippet name="q4_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[3]</linked_source>
  </snippet>
  <snippet name="q5_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[4]</linked_source>
  </snippet>
  <snippet name="q6_funnel_lower" language="lua">
   <global></global>
   <function>return -value</function>
   <linked_source>/controller/step/alpha_q[5]</linked_source>
  </snippet>
 </customMathEquations>
</root>
