<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="HydraulicServo" guid="{02fd166b-eb98-c537-3e99-8dd3a28b9ec0}" description="Hydraulic servo plant (valve + single-rod cylinder + mass-spring load) of eqs. (1)-(3), integrated by an adaptive Dormand-Prince 5(4) inside each communication step" version="0.1.0" copyright="Copyright (c) 2026 The hydraulic-servo-fmu authors" license="MIT OR Apache-2.0; texts in documentation/licenses/" generationTool="hydraulic-servo-fmu cargo-fmu 0.1.0" generationDateAndTime="1980-01-01T00:00:00Z" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="HydraulicServo" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="HydraulicServo" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <SimpleType name="Orifice" description="Valve orifice model when a chamber pressure leaves [Pr, Ps]">
      <Enumeration>
        <Item name="paper" value="1" description="Eqs. (2)-(3) verbatim, sqrt arguments clamped at 0 (no reverse flow)"/>
        <Item name="two_way" value="2" description="Turbulent orifice with signed sqrt: flow reverses outside [Pr, Ps]"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Init" description="How the plant starts">
      <Enumeration>
        <Item name="given" value="1" description="From P1_start, P2_start, v_start and y_start"/>
        <Item name="equilibrium" value="2" description="At rest at y_start: P1, P2 and u_trim solved at fmi2ExitInitializationMode, v = -d"/>
      </Enumeration>
    </SimpleType>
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
    <ScalarVariable name="u" valueReference="0" description="Servo-valve current (saturation is the controller&apos;s job)" causality="input" variability="continuous">
      <Real unit="A" displayUnit="mA" nominal="0.02" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d" valueReference="1" description="Velocity perturbation of eq. (1d): dy/dt = v + d" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" nominal="0.1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="F_load" valueReference="2" description="External force on the rod, opposing extension; enters (1c) as -F_load" causality="input" variability="continuous">
      <Real unit="N" nominal="10000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B" valueReference="3" description="Effective bulk modulus of the fluid (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="1000000" start="2.2e9"/>
    </ScalarVariable>
    <ScalarVariable name="Ps" valueReference="4" description="Supply pressure, absolute (&gt; Pr)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="3e7"/>
    </ScalarVariable>
    <ScalarVariable name="Pr" valueReference="5" description="Return pressure, absolute (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="100000"/>
    </ScalarVariable>
    <ScalarVariable name="m0" valueReference="6" description="Rod mass (m + m0 &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" start="50"/>
    </ScalarVariable>
    <ScalarVariable name="S1" valueReference="7" description="Piston area on the chamber-1 (cap) side (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="1e-6" start="0.0031"/>
    </ScalarVariable>
    <ScalarVariable name="S2" valueReference="8" description="Piston area on the chamber-2 (rod) side (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m2" min="1e-6" start="0.0015"/>
    </ScalarVariable>
    <ScalarVariable name="V0" valueReference="9" description="Chamber volume at y = 0 (&gt; 0); chamber volumes are V0 + S1*y and V0 - S2*y" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="1e-9" start="0.000458"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="10" description="Load mass (m + m0 &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="11" description="Viscous friction coefficient (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/s" min="0" start="590"/>
    </ScalarVariable>
    <ScalarVariable name="kl" valueReference="12" description="Load spring stiffness (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0" start="125000"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="13" description="Servo-valve flow gain (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.A.Pa0.5)" min="0" start="1.46e-5"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="14" description="Servo-valve leakage coefficient (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3/(s.Pa)" min="0" start="4.605e-13"/>
    </ScalarVariable>
    <ScalarVariable name="gamma" valueReference="15" description="Leakage reduction with opening, 1/(1 + gamma*|u|) (&gt;= 0; 1/A, the paper prints s-1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/A" min="0" start="10622"/>
    </ScalarVariable>
    <ScalarVariable name="P1_start" valueReference="16" description="Initial chamber-1 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="1.505e7"/>
    </ScalarVariable>
    <ScalarVariable name="P2_start" valueReference="17" description="Initial chamber-2 pressure, in [0, 2*Ps]; default (Ps+Pr)/2 of the nominal Ps, Pr" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="1.505e7"/>
    </ScalarVariable>
    <ScalarVariable name="v_start" valueReference="18" description="Initial rod velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y_start" valueReference="19" description="Initial rod position, inside the stroke -V0/S1 &lt; y &lt; V0/S2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="20" description="Integrator relative tolerance (0 &lt; rtol &lt;= 0.1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-12" max="0.1" start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="atol" valueReference="21" description="Integrator absolute tolerance, relative to the nominal values Ps (pressures), 1 m/s, 1 m (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1e-12" start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="max_step" valueReference="22" description="Largest internal integrator step (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-9" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="orifice" valueReference="23" description="Orifice model when a chamber pressure leaves [Pr, Ps]: 1 = paper, 2 = two_way" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Orifice" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="24" description="Rod position" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="25" description="Rod velocity state of eq. (1c) (the rod moves at v + d)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="P1" valueReference="26" description="Chamber-1 pressure, absolute" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar" nominal="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="P2" valueReference="27" description="Chamber-2 pressure, absolute" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar" nominal="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="Q1" valueReference="28" description="Valve flow into chamber 1, eq. (2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s"/>
    </ScalarVariable>
    <ScalarVariable name="Q2" valueReference="29" description="Valve flow into chamber 2, eq. (3)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m3/s"/>
    </ScalarVariable>
    <ScalarVariable name="F_hyd" valueReference="30" description="Hydraulic force S1*P1 - S2*P2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="n_steps" valueReference="31" description="Accepted internal integrator steps since initialization" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="n_rhs" valueReference="32" description="Right-hand-side evaluations since initialization" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="end_stops" valueReference="33" description="End stops at y_min and y_max (Hunt-Crossley contact); false: the paper&apos;s open stroke, leaving it is an error" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="y_min" valueReference="34" description="Lower end stop; default leaves a dead volume V0 + S1*y_min = 5.5e-5 m3 in chamber 1 (-V0/S1 &lt; y_min &lt; y_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="y_max" valueReference="35" description="Upper end stop; default leaves a dead volume V0 - S2*y_max = 5.3e-5 m3 in chamber 2 (y_min &lt; y_max &lt; V0/S2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" start="0.27"/>
    </ScalarVariable>
    <ScalarVariable name="k_stop" valueReference="36" description="End-stop contact stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0" start="1e9"/>
    </ScalarVariable>
    <ScalarVariable name="d_stop" valueReference="37" description="End-stop Hunt-Crossley damping: contact force k_stop*delta + d_stop*delta*d(delta)/dt, never pulling (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m2" min="0" start="5e9"/>
    </ScalarVariable>
    <ScalarVariable name="cavitation" valueReference="38" description="Pressure-dependent bulk modulus with entrained air (pressures stay &gt; 0); false: the constant B of the paper" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="air_fraction" valueReference="39" description="Undissolved air per liquid volume at atmospheric pressure, used with cavitation (0 &lt;= air_fraction &lt; 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.005"/>
    </ScalarVariable>
    <ScalarVariable name="n_poly" valueReference="40" description="Polytropic index of the entrained air, used with cavitation (&gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="1" start="1.4"/>
    </ScalarVariable>
    <ScalarVariable name="P_dissolve" valueReference="41" description="Absolute pressure at and above which all entrained air is dissolved: there the bulk modulus is B (&gt; 101325 Pa)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="3000000"/>
    </ScalarVariable>
    <ScalarVariable name="init" valueReference="42" description="Start: 1 = given (P1_start, P2_start, v_start, y_start), 2 = equilibrium at y_start (P1, P2, u_trim solved, v = -d)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Init" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="u_trim" valueReference="43" description="Holding current of init = equilibrium: u = u_trim keeps the rod at y_start (0 with init = given)" causality="output" variability="discrete" initial="calculated">
      <Real unit="A" displayUnit="mA"/>
    </ScalarVariable>
    <ScalarVariable name="F_stop" valueReference="44" description="End-stop contact force on the rod (0 between the stops)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="n_cavitation_events" valueReference="45" description="Excursions of P1 or P2 below 0 Pa absolute since initialization (each also logged as a warning; eq. (1) has no cavitation limit)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="der(P1)" valueReference="46" description="Eq. (1a): dP1/dt = E(P1)/(V0 + S1*y)*(Q1 - S1*v)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="27"/>
    </ScalarVariable>
    <ScalarVariable name="der(P2)" valueReference="47" description="Eq. (1b): dP2/dt = E(P2)/(V0 - S2*y)*(Q2 + S2*v)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="28"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="48" description="Eq. (1c): dv/dt = (S1*P1 - S2*P2 - b*v - kl*y - F_load + F_stop)/(m + m0)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="26"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="49" description="Eq. (1d): dy/dt = v + d" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="25"/>
    </ScalarVariable>
    <ScalarVariable name="spool" valueReference="50" description="Servo-valve spool position x_v, as the current that opens the valve as far (a state; constant with valve_bandwidth = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="A" displayUnit="mA" nominal="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="spool_rate" valueReference="51" description="Servo-valve spool velocity w_v = dx_v/dt (a state; constant with valve_bandwidth = 0)" causality="output" variability="continuous" initial="calculated">
      <Real unit="A/s" nominal="10"/>
    </ScalarVariable>
    <ScalarVariable name="der(spool)" valueReference="52" description="dx_v/dt = w_v (0 with valve_bandwidth = 0)" causality="local" variability="continuous" initial="calculated">
      <Real unit="A/s" derivative="51"/>
    </ScalarVariable>
    <ScalarVariable name="der(spool_rate)" valueReference="53" description="dw_v/dt = w^2*(clamp(u, +-u_rated) - x_v) - 2*zeta*w*w_v, w = 2*pi*valve_bandwidth (0 with valve_bandwidth = 0)" causality="local" variability="continuous" initial="calculated">
      <Real unit="A/s2" derivative="52"/>
    </ScalarVariable>
    <ScalarVariable name="valve_bandwidth" valueReference="54" description="Natural frequency of the servo-valve spool, a second-order lag from u to the opening of eqs. (2)-(3) (&gt;= 0; 0 = the paper&apos;s static valve, opening = u)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="valve_damping" valueReference="55" description="Damping ratio of the spool (&gt; 0; used with valve_bandwidth &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="u_rated" valueReference="56" description="Rated current: the spool&apos;s travel, |opening| &lt;= u_rated and the command clamped to it (&gt; 0; used with valve_bandwidth &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="A" displayUnit="mA" min="0" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="y_resolution" valueReference="57" description="Quantization step of y_meas, rounding to the nearest multiple (&gt;= 0; 0 = exact)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y_noise" valueReference="58" description="Standard deviation of the white position noise of y_meas, one sample per communication point (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="P_noise" valueReference="59" description="Standard deviation of the white pressure noise of P1_meas and P2_meas, one sample per communication point (&gt;= 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" displayUnit="bar" min="0" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="noise_seed" valueReference="60" description="Seed of the sensors&apos; noise: the same seed gives the same samples" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y_meas" valueReference="61" description="Measured rod position: y plus noise (y_noise), quantized to y_resolution" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm" nominal="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="P1_meas" valueReference="62" description="Measured chamber-1 pressure: P1 plus noise (P_noise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar" nominal="1e7"/>
    </ScalarVariable>
    <ScalarVariable name="P2_meas" valueReference="63" description="Measured chamber-2 pressure: P2 plus noise (P_noise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa" displayUnit="bar" nominal="1e7"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="30" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="47" dependencies="1 2 25 26 27 51" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="1 2 25 26 28 51" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="2 3 25 26 27 28" dependenciesKind="dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="2 26" dependenciesKind="dependent dependent"/>
      <Unknown index="53" dependencies="52" dependenciesKind="dependent"/>
      <Unknown index="54" dependencies="1 51 52" dependenciesKind="dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="25" dependencies="20" dependenciesKind="dependent"/>
      <Unknown index="26" dependencies="19" dependenciesKind="dependent"/>
      <Unknown index="27" dependencies="17" dependenciesKind="dependent"/>
      <Unknown index="28" dependencies="18" dependenciesKind="dependent"/>
      <Unknown index="29" dependencies="1 5 6 14 15 16 17 24 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="30" dependencies="1 5 6 14 15 16 18 24 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="31" dependencies="8 9 17 18" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies="2 19 20 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies="1 2 4 5 6 8 10 14 15 16 17 19 20 24 34 35 36 39 40 41 42 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="48" dependencies="1 2 4 5 6 9 10 14 15 16 18 19 20 24 34 35 36 39 40 41 42 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="49" dependencies="2 3 7 8 9 11 12 13 17 18 19 20 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="50" dependencies="2 19" dependenciesKind="dependent dependent"/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies="1 55 57" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="62" dependencies="20 58 59 61" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="63" dependencies="17 60 61" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="64" dependencies="18 60 61" dependenciesKind="dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
