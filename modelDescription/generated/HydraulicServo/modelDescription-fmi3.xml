<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="HydraulicServo" instantiationToken="{02fd166b-eb98-c537-3e99-8dd3a28b9ec0}" description="Hydraulic servo plant (valve + single-rod cylinder + mass-spring load) of eqs. (1)-(3), integrated by an adaptive Dormand-Prince 5(4) inside each communication step" version="0.1.0" copyright="Copyright (c) 2026 The hydraulic-servo-fmu authors" license="MIT OR Apache-2.0; texts in documentation/licenses/" generationTool="hydraulic-servo-fmu cargo-fmu 0.1.0" generationDateAndTime="1980-01-01T00:00:00Z" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="HydraulicServo" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" needsCompletedIntegratorStep="true" providesEvaluateDiscreteStates="false" providesDirectionalDerivatives="true" providesAdjointDerivatives="true"/>
  <CoSimulation modelIdentifier="HydraulicServo" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" providesDirectionalDerivatives="true" providesAdjointDerivatives="true"/>
  <UnitDefinitions>
    <Unit name="A">
      <BaseUnit A="1"/>
      <DisplayUnit name="mA" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5" offset="0"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="m3/(s.A.Pa0.5)"/>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
    </Unit>
    <Unit name="1/A">
      <BaseUnit A="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="N.s/m2">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
    <Unit name="Pa/s">
      <BaseUnit kg="1" m="-1" s="-3"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="A/s">
      <BaseUnit s="-1" A="1"/>
    </Unit>
    <Unit name="A/s2">
      <BaseUnit s="-2" A="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Orifice" description="Valve orifice model when a chamber pressure leaves [Pr, Ps]">
      <Item name="paper" value="1" description="Eqs. (2)-(3) verbatim, sqrt arguments clamped at 0 (no reverse flow)"/>
      <Item name="two_way" value="2" description="Turbulent orifice with signed sqrt: flow reverses outside [Pr, Ps]"/>
    </EnumerationType>
    <EnumerationType name="Init" description="How the plant starts">
      <Item name="given" value="1" description="From P1_start, P2_start, v_start and y_start"/>
      <Item name="equilibrium" value="2" description="At rest at y_start: P1, P2 and u_trim solved at fmi2ExitInitializationMode, v = -d"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: initialization, solver statistics, state save/restore."/>
    <Category name="logStatusWarning" description="Warnings: conditions that do not stop the computation (the call returns OK) and degraded results (the call returns Warning)."/>
    <Category name="logStatusDiscard" description="Calls that returned Discard."/>
    <Category name="logStatusError" description="Calls that returned Error."/>
    <Category name="logStatusFatal" description="Calls that returned Fatal."/>
    <Category name="logAll" description="Everything, including every FMI call."/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-8" stepSize="0.0001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="2147483647" causality="independent" variability="continuous" description="Simulation time"/>
    <Float64 name="u" valueReference="0" description="Servo-valve current (saturation is the controller&apos;s job)" causality="input" variability="continuous" unit="A" displayUnit="mA" nominal="0.02" start="0"/>
    <Float64 name="d" valueReference="1" description="Velocity perturbation of eq. (1d): dy/dt = v + d" causality="input" variability="continuous" unit="m/s" displayUnit="mm/s" nominal="0.1" start="0"/>
    <Float64 name="F_load" valueReference="2" description="External force on the rod, opposing extension; enters (1c) as -F_load" causality="input" variability="continuous" unit="N" nominal="10000" start="0"/>
    <Float64 name="B" valueReference="3" description="Effective bulk modulus of the fluid (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="1000000" start="2.2e9"/>
    <Float64 name="Ps" valueReference="4" description="Supply pressure, absolute (&gt; Pr)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="3e7"/>
    <Float64 name="Pr" valueReference="5" description="Return pressure, absolute (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="100000"/>
    <Float64 name="m0" valueReference="6" description="Rod mass (m + m0 &gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0" start="50"/>
    <Float64 name="S1" valueReference="7" description="Piston area on the chamber-1 (cap) side (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m2" min="1e-6" start="0.0031"/>
    <Float64 name="S2" valueReference="8" description="Piston area on the chamber-2 (rod) side (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m2" min="1e-6" start="0.0015"/>
    <Float64 name="V0" valueReference="9" description="Chamber volume at y = 0 (&gt; 0); chamber volumes are V0 + S1*y and V0 - S2*y" causality="parameter" variability="fixed" initial="exact" unit="m3" min="1e-9" start="0.000458"/>
    <Float64 name="m" valueReference="10" description="Load mass (m + m0 &gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0" start="20"/>
    <Float64 name="b" valueReference="11" description="Viscous friction coefficient (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="kg/s" min="0" start="590"/>
    <Float64 name="kl" valueReference="12" description="Load spring stiffness (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="N/m" min="0" start="125000"/>
    <Float64 name="k" valueReference="13" description="Servo-valve flow gain (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="m3/(s.A.Pa0.5)" min="0" start="1.46e-5"/>
    <Float64 name="alpha" valueReference="14" description="Servo-valve leakage coefficient (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="m3/(s.Pa)" min="0" start="4.605e-13"/>
    <Float64 name="gamma" valueReference="15" description="Leakage reduction with opening, 1/(1 + gamma*|u|) (&gt;= 0; 1/A, the paper prints s-1)" causality="parameter" variability="fixed" initial="exact" unit="1/A" min="0" start="10622"/>
    <Float64 name="P1_start" valueReference="16" description="Initial chamber-1 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="1.505e7"/>
    <Float64 name="P2_start" valueReference="17" description="Initial chamber-2 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="1.505e7"/>
    <Float64 name="v_start" valueReference="18" description="Initial rod velocity" causality="parameter" variability="fixed" initial="exact" unit="m/s" displayUnit="mm/s" start="0"/>
    <Float64 name="y_start" valueReference="19" description="Initial rod position, inside the stroke -V0/S1 &lt; y &lt; V0/S2" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" start="0"/>
    <Float64 name="rtol" valueReference="20" description="Integrator relative tolerance (0 &lt; rtol &lt;= 0.1)" causality="parameter" variability="fixed" initial="exact" unit="1" min="1e-12" max="0.1" start="1e-8"/>
    <Float64 name="atol" valueReference="21" description="Integrator absolute tolerance, relative to the nominal values Ps (pressures), 1 m/s, 1 m (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="1e-12" start="1e-8"/>
    <Float64 name="max_step" valueReference="22" description="Largest internal integrator step (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-9" start="0.001"/>
    <Enumeration name="orifice" valueReference="23" description="Orifice model when a chamber pressure leaves [Pr, Ps]: 1 = paper, 2 = two_way" causality="parameter" variability="fixed" initial="exact" declaredType="Orifice" start="1"/>
    <Float64 name="y" valueReference="24" description="Rod position" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm" nominal="0.1"/>
    <Float64 name="v" valueReference="25" description="Rod velocity state of eq. (1c) (the rod moves at v + d)" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" nominal="1"/>
    <Float64 name="P1" valueReference="26" description="Chamber-1 pressure, absolute" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar" nominal="1e7"/>
    <Float64 name="P2" valueReference="27" description="Chamber-2 pressure, absolute" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar" nominal="1e7"/>
    <Float64 name="Q1" valueReference="28" description="Valve flow into chamber 1, eq. (2)" causality="output" variability="continuous" initial="calculated" unit="m3/s"/>
    <Float64 name="Q2" valueReference="29" description="Valve flow into chamber 2, eq. (3)" causality="output" variability="continuous" initial="calculated" unit="m3/s"/>
    <Float64 name="F_hyd" valueReference="30" description="Hydraulic force S1*P1 - S2*P2" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Int32 name="n_steps" valueReference="31" description="Accepted internal integrator steps since initialization" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="n_rhs" valueReference="32" description="Right-hand-side evaluations since initialization" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="end_stops" valueReference="33" description="End stops at y_min and y_max (Hunt-Crossley contact); false: the paper&apos;s open stroke, leaving it is an error" causality="parameter" variability="fixed" initial="exact" start="true"/>
    <Float64 name="y_min" valueReference="34" description="Lower end stop; default leaves a dead volume V0 + S1*y_min = 5.5e-5 m3 in chamber 1 (-V0/S1 &lt; y_min &lt; y_max)" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" start="-0.05"/>
    <Float64 name="y_max" valueReference="35" description="Upper end stop; default leaves a dead volume V0 - S2*y_max = 5.3e-5 m3 in chamber 2 (y_min &lt; y_max &lt; V0/S2)" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" start="0.27"/>
    <Float64 name="k_stop" valueReference="36" description="End-stop contact stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="N/m" min="0" start="1e9"/>
    <Float64 name="d_stop" valueReference="37" description="End-stop Hunt-Crossley damping: contact force k_stop*delta + d_stop*delta*d(delta)/dt, never pulling (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="N.s/m2" min="0" start="5e9"/>
    <Boolean name="cavitation" valueReference="38" description="Pressure-dependent bulk modulus with entrained air (pressures stay &gt; 0); false: the constant B of the paper" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="air_fraction" valueReference="39" description="Undissolved air per liquid volume at atmospheric pressure, used with cavitation (0 &lt;= air_fraction &lt; 1)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" max="1" start="0.005"/>
    <Float64 name="n_poly" valueReference="40" description="Polytropic index of the entrained air, used with cavitation (&gt;= 1)" causality="parameter" variability="fixed" initial="exact" unit="1" min="1" start="1.4"/>
    <Float64 name="P_dissolve" valueReference="41" description="Absolute pressure at and above which all entrained air is dissolved: there the bulk modulus is B (&gt; 101325 Pa)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="3000000"/>
    <Enumeration name="init" valueReference="42" description="Start: 1 = given (P1_start, P2_start, v_start, y_start), 2 = equilibrium at y_start (P1, P2, u_trim solved, v = -d)" causality="parameter" variability="fixed" initial="exact" declaredType="Init" start="1"/>
    <Float64 name="u_trim" valueReference="43" description="Holding current of init = equilibrium: u = u_trim keeps the rod at y_start (0 with init = given)" causality="output" variability="discrete" initial="calculated" unit="A" displayUnit="mA"/>
    <Float64 name="F_stop" valueReference="44" description="End-stop contact force on the rod (0 between the stops)" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Int32 name="n_cavitation_events" valueReference="45" description="Excursions of P1 or P2 below 0 Pa absolute since initialization (each also logged as a warning; eq. (1) has no cavitation limit)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="der(P1)" valueReference="46" description="Eq. (1a): dP1/dt = E(P1)/(V0 + S1*y)*(Q1 - S1*v)" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="26"/>
    <Float64 name="der(P2)" valueReference="47" description="Eq. (1b): dP2/dt = E(P2)/(V0 - S2*y)*(Q2 + S2*v)" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="27"/>
    <Float64 name="der(v)" valueReference="48" description="Eq. (1c): dv/dt = (S1*P1 - S2*P2 - b*v - kl*y - F_load + F_stop)/(m + m0)" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="25"/>
    <Float64 name="der(y)" valueReference="49" description="Eq. (1d): dy/dt = v + d" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="24"/>
    <Float64 name="spool" valueReference="50" description="Servo-valve spool position x_v, as the current that opens the valve as far (a state; constant with valve_bandwidth = 0)" causality="output" variability="continuous" initial="calculated" unit="A" displayUnit="mA" nominal="0.02"/>
    <Float64 name="spool_rate" valueReference="51" description="Servo-valve spool velocity w_v = dx_v/dt (a state; constant with valve_bandwidth = 0)" causality="output" variability="continuous" initial="calculated" unit="A/s" nominal="10"/>
    <Float64 name="der(spool)" valueReference="52" description="dx_v/dt = w_v (0 with valve_bandwidth = 0)" causality="local" variability="continuous" initial="calculated" unit="A/s" derivative="50"/>
    <Float64 name="der(spool_rate)" valueReference="53" description="dw_v/dt = w^2*(clamp(u, +-u_rated) - x_v) - 2*zeta*w*w_v, w = 2*pi*valve_bandwidth (0 with valve_bandwidth = 0)" causality="local" variability="continuous" initial="calculated" unit="A/s2" derivative="51"/>
    <Float64 name="valve_bandwidth" valueReference="54" description="Natural frequency of the servo-valve spool, a second-order lag from u to the opening of eqs. (2)-(3) (&gt;= 0; 0 = the paper&apos;s static valve, opening = u)" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0" start="0"/>
    <Float64 name="valve_damping" valueReference="55" description="Damping ratio of the spool (&gt; 0; used with valve_bandwidth &gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0" start="0.7"/>
    <Float64 name="u_rated" valueReference="56" description="Rated current: the spool&apos;s travel, |opening| &lt;= u_rated and the command clamped to it (&gt; 0; used with valve_bandwidth &gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="A" displayUnit="mA" min="0" start="0.02"/>
    <Float64 name="y_resolution" valueReference="57" description="Quantization step of y_meas, rounding to the nearest multiple (&gt;= 0; 0 = exact)" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="0" start="0"/>
    <Float64 name="y_noise" valueReference="58" description="Standard deviation of the white position noise of y_meas, one sample per communication point (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="0" start="0"/>
    <Float64 name="P_noise" valueReference="59" description="Standard deviation of the white pressure noise of P1_meas and P2_meas, one sample per communication point (&gt;= 0)" causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="0"/>
    <Int32 name="noise_seed" valueReference="60" description="Seed of the sensors&apos; noise: the same seed gives the same samples" causality="parameter" variability="fixed" initial="exact" start="1"/>
    <Float64 name="y_meas" valueReference="61" description="Measured rod position: y plus noise (y_noise), quantized to y_resolution" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm" nominal="0.1"/>
    <Float64 name="P1_meas" valueReference="62" description="Measured chamber-1 pressure: P1 plus noise (P_noise)" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar" nominal="1e7"/>
    <Float64 name="P2_meas" valueReference="63" description="Measured chamber-2 pressure: P2 plus noise (P_noise)" causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar" nominal="1e7"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="25" dependencies=""/>
    <Output valueReference="26" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies="0" dependenciesKind="dependent"/>
    <Output valueReference="29" dependencies="0" dependenciesKind="dependent"/>
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="43" dependencies=""/>
    <Output valueReference="44" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="50" dependencies=""/>
    <Output valueReference="51" dependencies=""/>
    <Output valueReference="61" dependencies=""/>
    <Output valueReference="62" dependencies=""/>
    <Output valueReference="63" dependencies=""/>
    <ContinuousStateDerivative valueReference="46" dependencies="0 1 24 25 26 50" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="47" dependencies="0 1 24 25 27 50" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="48" dependencies="1 2 24 25 26 27" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
    <ContinuousStateDerivative valueReference="49" dependencies="1 25" dependenciesKind="dependent dependent"/>
    <ContinuousStateDerivative valueReference="52" dependencies="51" dependenciesKind="dependent"/>
    <ContinuousStateDerivative valueReference="53" dependencies="0 50 51" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="24" dependencies="19" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="25" dependencies="18" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="26" dependencies="16" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="27" dependencies="17" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="28" dependencies="0 4 5 13 14 15 16 23 54" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="29" dependencies="0 4 5 13 14 15 17 23 54" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="30" dependencies="7 8 16 17" dependenciesKind="dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="31" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies=""/>
    <InitialUnknown valueReference="43" dependencies=""/>
    <InitialUnknown valueReference="44" dependencies="1 18 19 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="45" dependencies=""/>
    <InitialUnknown valueReference="46" dependencies="0 1 3 4 5 7 9 13 14 15 16 18 19 23 33 34 35 38 39 40 41 54" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="47" dependencies="0 1 3 4 5 8 9 13 14 15 17 18 19 23 33 34 35 38 39 40 41 54" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="48" dependencies="1 2 6 7 8 10 11 12 16 17 18 19 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="49" dependencies="1 18" dependenciesKind="dependent dependent"/>
    <InitialUnknown valueReference="50" dependencies=""/>
    <InitialUnknown valueReference="51" dependencies=""/>
    <InitialUnknown valueReference="52" dependencies=""/>
    <InitialUnknown valueReference="53" dependencies="0 54 56" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="61" dependencies="19 57 58 60" dependenciesKind="dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="62" dependencies="16 59 60" dependenciesKind="dependent dependent dependent"/>
    <InitialUnknown valueReference="63" dependencies="17 59 60" dependenciesKind="dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
