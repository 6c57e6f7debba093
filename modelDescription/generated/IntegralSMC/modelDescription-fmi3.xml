<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="IntegralSMC" instantiationToken="{30d1eb36-3508-f814-12a4-2097b994b860}" description="Integral sliding-mode position controller with realizable reference and sliding-mode observer for a hydraulic servo (also P, PI, PI with anti-windup)." version="0.1.0" copyright="Copyright (c) 2026 The hydraulic-servo-fmu authors" license="MIT OR Apache-2.0; texts in documentation/licenses/" generationTool="hydraulic-servo-fmu cargo-fmu 0.1.0" generationDateAndTime="1980-01-01T00:00:00Z" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="IntegralSMC" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000" offset="0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m.s">
      <BaseUnit m="1" s="1"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="bar" factor="1e-5" offset="0"/>
    </Unit>
    <Unit name="1/Pa">
      <BaseUnit kg="-1" m="1" s="2"/>
    </Unit>
    <Unit name="Pa.s/m">
      <BaseUnit kg="1" m="-2" s="-1"/>
    </Unit>
    <Unit name="Pa/m">
      <BaseUnit kg="1" m="-2" s="-2"/>
    </Unit>
    <Unit name="Pa/(m.s)">
      <BaseUnit kg="1" m="-2" s="-3"/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
      <DisplayUnit name="mA" factor="1000" offset="0"/>
    </Unit>
    <Unit name="A/m">
      <BaseUnit m="-1" A="1"/>
    </Unit>
    <Unit name="A/(m.s)">
      <BaseUnit m="-1" s="-1" A="1"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/(s.A.Pa0.5)"/>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="LawType" description="Control law.">
      <Item name="P" value="1" description="u = k0*(y_ref - y)"/>
      <Item name="PI" value="2" description="u = k0*(y_ref - y) - ki*y_int, der(y_int) = y - y_ref"/>
      <Item name="PI_antiwindup" value="3" description="PI with the anti-windup scheme chosen by the parameter antiwindup"/>
      <Item name="ISMC" value="4" description="integral sliding mode, eqs. (5)-(6): u = -u_max*switch(sigma), der(y_int) = y - y_ref"/>
      <Item name="ISMC_realizable" value="5" description="integral sliding mode with realizable reference, eq. (19): der(y_int) = y - y_ref - sigma/C3"/>
    </EnumerationType>
    <EnumerationType name="SwitchingType" description="Function replacing sign(sigma) in eq. (5).">
      <Item name="sign" value="1" description="sign(sigma)"/>
      <Item name="tanh" value="2" description="tanh(A*sigma)"/>
      <Item name="sat" value="3" description="max(-1, min(1, sigma/phi))"/>
    </EnumerationType>
    <EnumerationType name="FeedbackType" description="Where the sliding surface takes the velocity and the force E.">
      <Item name="full_state" value="1" description="measured v and E = S1*P1 - S2*P2"/>
      <Item name="observer" value="2" description="v_hat and E_hat of the sliding-mode observer (25)-(29); v, P1, P2 are ignored"/>
    </EnumerationType>
    <EnumerationType name="AntiWindupType" description="Anti-windup scheme of law = PI_antiwindup.">
      <Item name="clamping" value="1" description="conditional integration: der(y_int) = 0 while u is saturated and integrating would drive it further out"/>
      <Item name="back_calculation" value="2" description="back-calculation: der(y_int) = y - y_ref - (sat(u) - u)/(ki*Tt)"/>
    </EnumerationType>
    <EnumerationType name="DiscretizationType" description="Discretization of the sliding-mode laws at the communication step.">
      <Item name="explicit" value="1" description="u_k = -u_max*switch(sigma_k), y_int in internal sub-steps; chatters above a step limit"/>
      <Item name="implicit" value="2" description="backward Euler (Acary-Brogliato): u_k puts sigma(t_k + h) of the nominal model on the switching law"/>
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
    <Float64 name="y_ref" valueReference="0" description="Reference rod position y_ref." causality="input" variability="continuous" unit="m" displayUnit="mm" nominal="0.1" start="0.2"/>
    <Float64 name="y" valueReference="1" description="Measured rod position y." causality="input" variability="continuous" unit="m" displayUnit="mm" nominal="0.1" start="0"/>
    <Float64 name="v" valueReference="2" description="Rod velocity v (state of eq. 1c); used only with feedback = full_state." causality="input" variability="continuous" unit="m/s" displayUnit="mm/s" nominal="1" start="0"/>
    <Float64 name="P1" valueReference="3" description="Chamber pressure P1 (absolute); used only with feedback = full_state." causality="input" variability="continuous" unit="Pa" displayUnit="bar" nominal="1e7" start="1.505e7"/>
    <Float64 name="P2" valueReference="4" description="Chamber pressure P2 (absolute); used only with feedback = full_state." causality="input" variability="continuous" unit="Pa" displayUnit="bar" nominal="1e7" start="1.505e7"/>
    <Enumeration name="law" valueReference="5" description="Control law." causality="parameter" variability="fixed" initial="exact" declaredType="LawType" start="5"/>
    <Enumeration name="switching" valueReference="6" description="Switching function of the sliding-mode laws." causality="parameter" variability="fixed" initial="exact" declaredType="SwitchingType" start="1"/>
    <Enumeration name="feedback" valueReference="7" description="Source of v and E in the sliding surface (6)." causality="parameter" variability="fixed" initial="exact" declaredType="FeedbackType" start="1"/>
    <Enumeration name="antiwindup" valueReference="8" description="Anti-windup scheme of law = PI_antiwindup: conditional integration (clamping) or back-calculation with tracking time Tt." causality="parameter" variability="fixed" initial="exact" declaredType="AntiWindupType" start="1"/>
    <Float64 name="k0" valueReference="9" description="Proportional gain of P, PI, PI_antiwindup." causality="parameter" variability="tunable" initial="exact" unit="A/m" min="0" start="0.5"/>
    <Float64 name="ki" valueReference="10" description="Integral gain of PI, PI_antiwindup." causality="parameter" variability="tunable" initial="exact" unit="A/(m.s)" min="0" start="0.5"/>
    <Float64 name="Tt" valueReference="11" description="Tracking time constant Tt of antiwindup = back_calculation (law = PI_antiwindup): der(y_int) gets -(sat(u) - u)/(ki*Tt)." causality="parameter" variability="tunable" initial="exact" unit="s" min="0" start="1"/>
    <Float64 name="lambda" valueReference="12" description="Triple pole -lambda of the sliding dynamics (12); ISMC_realizable needs lambda &gt; sqrt(kl/(3*(m+m0))) (21)." causality="parameter" variability="tunable" initial="exact" unit="1/s" min="0" start="90"/>
    <Float64 name="A" valueReference="13" description="Slope of switching = tanh: tanh(A*sigma)." causality="parameter" variability="tunable" initial="exact" unit="1/Pa" min="0" start="2e-6"/>
    <Float64 name="phi" valueReference="14" description="Boundary-layer width of switching = sat: sat(sigma/phi)." causality="parameter" variability="tunable" initial="exact" unit="Pa" displayUnit="bar" min="0" start="500000"/>
    <Float64 name="u_max" valueReference="15" description="Valve current limit of the saturation (4)." causality="parameter" variability="tunable" initial="exact" unit="A" displayUnit="mA" min="1e-6" start="0.02"/>
    <Float64 name="m" valueReference="16" description="Nominal load mass (design)." causality="parameter" variability="fixed" initial="exact" unit="kg" min="0" start="20"/>
    <Float64 name="m0" valueReference="17" description="Nominal rod mass (design)." causality="parameter" variability="fixed" initial="exact" unit="kg" min="0" start="50"/>
    <Float64 name="S1" valueReference="18" description="Piston area, chamber 1 (design)." causality="parameter" variability="fixed" initial="exact" unit="m2" min="1e-6" start="0.0031"/>
    <Float64 name="S2" valueReference="19" description="Piston area, chamber 2 (design)." causality="parameter" variability="fixed" initial="exact" unit="m2" min="1e-6" start="0.0015"/>
    <Float64 name="b" valueReference="20" description="Nominal friction coefficient (design)." causality="parameter" variability="fixed" initial="exact" unit="N.s/m" min="0" start="590"/>
    <Float64 name="kl" valueReference="21" description="Nominal spring constant (design); E_e = kl*y_ref in sigma." causality="parameter" variability="fixed" initial="exact" unit="N/m" min="0" start="125000"/>
    <Float64 name="L1" valueReference="22" description="Observer gain L1 of eq. (25)." causality="parameter" variability="fixed" initial="exact" unit="N/s" min="0" start="1e7"/>
    <Float64 name="L2" valueReference="23" description="Observer gain L2 of eq. (26)." causality="parameter" variability="fixed" initial="exact" unit="m/s2" min="0" start="3000"/>
    <Float64 name="L3" valueReference="24" description="Observer gain L3 of eq. (27)." causality="parameter" variability="fixed" initial="exact" unit="m/s" displayUnit="mm/s" min="0" start="30"/>
    <Float64 name="y_hat_start" valueReference="25" description="Observer start y_hat(0)." causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" start="-0.1"/>
    <Float64 name="v_hat_start" valueReference="26" description="Observer start v_hat(0)." causality="parameter" variability="fixed" initial="exact" unit="m/s" displayUnit="mm/s" start="0"/>
    <Float64 name="E_hat_start" valueReference="27" description="Observer start Delta(0) (E_hat)." causality="parameter" variability="fixed" initial="exact" unit="N" start="0"/>
    <Float64 name="tau_z2" valueReference="28" description="Time constant of the first-order filter giving z2 = [v_hat + L3*sign(y - y_hat)]_eq (29), Utkin&apos;s equivalent-control method; choose &gt;= the communication step." causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="3e-5"/>
    <Float64 name="tau_z1" valueReference="29" description="Time constant of the first-order filter giving z1 = [Delta + (m+m0)*L2*sign(z2 - v_hat)]_eq (28); choose &gt;= the communication step." causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="3e-5"/>
    <Float64 name="internal_step" valueReference="30" description="Largest internal integration step: each communication step h is split into ceil(h/internal_step) equal sub-steps." causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-9" start="1e-6"/>
    <Float64 name="u" valueReference="31" description="Valve current u_k, saturated per (4); direct feedthrough, held over the communication step. With the implicit law and a real sensor and valve declared (y_resolution or y_noise &gt; 0, valve_bandwidth &gt; 0), the law samples at the shortest multiple of the step over which the told valve responds and u is held between its samples." causality="output" variability="continuous" initial="calculated" unit="A" displayUnit="mA"/>
    <Float64 name="sigma" valueReference="32" description="Sliding surface sigma of (6) at the current inputs (at the law&apos;s last sample, where it samples slower than the step)." causality="output" variability="continuous" initial="calculated" unit="Pa" displayUnit="bar"/>
    <Float64 name="y_int" valueReference="33" description="Integral state y_int (integral of y - y_ref, with the law&apos;s correction; 0 for P)." causality="output" variability="continuous" initial="calculated" unit="m.s"/>
    <Float64 name="y_hat" valueReference="34" description="Observer estimate of y (27); with discretization = implicit, brought up to the current sample of y (the law&apos;s last sample, where it samples slower than the step)." causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm" nominal="0.1"/>
    <Float64 name="v_hat" valueReference="35" description="Observer estimate of v + d (26), at the current sample of y with discretization = implicit." causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" nominal="1"/>
    <Float64 name="E_hat" valueReference="36" description="Observer state Delta (25): estimate of E = S1*P1 - S2*P2 up to b*d - dkl*y (36), at the current sample of y with discretization = implicit." causality="output" variability="continuous" initial="calculated" unit="N" nominal="10000"/>
    <Boolean name="saturated" valueReference="37" description="Whether the law&apos;s command is at or beyond +-u_max." causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="C1" valueReference="38" description="Surface gain C1 = -S2/S1 (9)." causality="calculatedParameter" variability="tunable" initial="calculated" unit="1"/>
    <Float64 name="C2" valueReference="39" description="Surface gain C2 = (3*lambda*(m+m0) - b)/S1 (13)." causality="calculatedParameter" variability="tunable" initial="calculated" unit="Pa.s/m"/>
    <Float64 name="C3" valueReference="40" description="Surface gain C3 = (3*lambda^2*(m+m0) - kl)/S1 (14)." causality="calculatedParameter" variability="tunable" initial="calculated" unit="Pa/m"/>
    <Float64 name="C4" valueReference="41" description="Surface gain C4 = +lambda^3*(m+m0)/S1 (15, sign corrected)." causality="calculatedParameter" variability="tunable" initial="calculated" unit="Pa/(m.s)"/>
    <Enumeration name="discretization" valueReference="42" description="Discretization of the sliding-mode laws (ISMC, ISMC_realizable): explicit u_k = -u_max*switch(sigma_k), or implicit u_k from sigma at t_k + h predicted with the nominal model (chattering-free at any step)." causality="parameter" variability="fixed" initial="exact" declaredType="DiscretizationType" start="2"/>
    <Float64 name="B" valueReference="43" description="Nominal bulk modulus (design; discretization = implicit)." causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="1000000" start="2.2e9"/>
    <Float64 name="Ps" valueReference="44" description="Nominal supply pressure, absolute (design; discretization = implicit)." causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="3e7"/>
    <Float64 name="Pr" valueReference="45" description="Nominal return pressure, absolute (design; discretization = implicit)." causality="parameter" variability="fixed" initial="exact" unit="Pa" displayUnit="bar" min="0" start="100000"/>
    <Float64 name="V0" valueReference="46" description="Nominal chamber volume at y = 0 (design; discretization = implicit)." causality="parameter" variability="fixed" initial="exact" unit="m3" min="1e-9" start="0.000458"/>
    <Float64 name="k" valueReference="47" description="Nominal servo-valve flow gain (design; discretization = implicit)." causality="parameter" variability="fixed" initial="exact" unit="m3/(s.A.Pa0.5)" min="1e-12" start="1.46e-5"/>
    <Float64 name="observer_step" valueReference="48" description="Largest step of the observer with discretization = implicit (ISMC, ISMC_realizable): each communication step h is split into ceil(h/observer_step) observer sub-steps. Otherwise the observer shares the law&apos;s internal_step." causality="parameter" variability="fixed" initial="exact" unit="s" min="1e-9" start="1e-5"/>
    <Float64 name="observer_horizon" valueReference="49" description="Shortest prediction horizon of the implicit law with feedback = observer: u_k puts sigma on the switching law at t_k + max(h, observer_horizon), so that steps shorter than the observer&apos;s own time scale do not pass its injection on to u." causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="0.0001"/>
    <Float64 name="valve_bandwidth" valueReference="50" description="Nominal bandwidth of the servo-valve spool, a second-order lag from u to the opening, in the implicit law&apos;s one-step model and its observer&apos;s known input (design; discretization = implicit; &gt;= 0, 0 = a static valve, the paper&apos;s)." causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0" start="0"/>
    <Float64 name="valve_damping" valueReference="51" description="Nominal damping ratio of the spool (design; used with valve_bandwidth &gt; 0; &gt; 0)." causality="parameter" variability="fixed" initial="exact" unit="1" min="0" start="0.7"/>
    <Float64 name="valve_horizon" valueReference="52" description="Shortest prediction horizon of the implicit law with valve_bandwidth &gt; 0: u_k puts sigma on the switching law at t_k + max(h, valve_horizon), with the opening following the spool&apos;s lag over it. Not used with a declared sensor (y_resolution or y_noise &gt; 0): the law then samples at its own period and predicts over it, with the observer over at least half a period of the hydraulic oscillator." causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="0.003"/>
    <Float64 name="y_filter" valueReference="53" description="Time constant of a first-order low-pass filter of y before the observer of the implicit law (discretization = implicit; &gt;= 0, 0 = none): it spreads a quantization step or a noise sample of y over y_filter, instead of differentiating it within one sample." causality="parameter" variability="fixed" initial="exact" unit="s" min="0" start="0"/>
    <Float64 name="y_resolution" valueReference="54" description="Declared quantization step of the measured y (design; &gt;= 0, 0 = exact). With y_resolution or y_noise &gt; 0 and discretization = implicit: with feedback = observer the observer keeps the chamber pressures; with valve_bandwidth &gt; 0 the law samples at T = n*h, the least multiple of the communication step h with 2*pi*valve_bandwidth*T &gt;= 1/4 (observer) or &gt;= 1 (full state), holds u over the n steps and predicts with the exact solution of its linearized model: with full state over T with the static valve, with the observer over max(T, pi/omega_h), half the period of the hydraulic oscillator omega_h = sqrt(B*(S1^2/V1 + S2^2/V2)/(m+m0)) at the current y, through the spool&apos;s lag. 0 and y_noise = 0: as without these parameters." causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="0" start="0"/>
    <Float64 name="y_noise" valueReference="55" description="Declared white-noise rms of the measured y, one sample per communication step (design; &gt;= 0, 0 = none); see y_resolution." causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="0" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="31" dependencies="0 1 2 3 4" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="32" dependencies="0 1 2 3 4" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="35" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="36" dependencies="1" dependenciesKind="dependent"/>
    <Output valueReference="37" dependencies="0 1 2 3 4" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="31" dependencies="0 1 2 3 4 5 6 7 9 12 13 14 15 16 17 18 19 20 21 26 27 42 43 44 45 46 47 49 50 51 52 54 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="32" dependencies="0 1 2 3 4 7 12 16 17 18 19 20 21 26 27" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="33" dependencies=""/>
    <InitialUnknown valueReference="34" dependencies="25" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="35" dependencies="26" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="36" dependencies="27" dependenciesKind="dependent"/>
    <InitialUnknown valueReference="37" dependencies="0 1 2 3 4 5 6 7 9 12 13 14 15 16 17 18 19 20 21 26 27 42 43 44 45 46 47 49 50 51 52 54 55" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="38" dependencies="18 19" dependenciesKind="dependent dependent"/>
    <InitialUnknown valueReference="39" dependencies="12 16 17 18 20" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="40" dependencies="12 16 17 18 21" dependenciesKind="dependent dependent dependent dependent dependent"/>
    <InitialUnknown valueReference="41" dependencies="12 16 17 18" dependenciesKind="dependent dependent dependent dependent"/>
  </ModelStructure>
</fmiModelDescription>
