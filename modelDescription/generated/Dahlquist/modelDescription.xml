<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Dahlquist" guid="{08a84178-5419-9933-248c-d932e7909170}" description="Dahlquist&apos;s test equation der(x) = -k*x (Co-Simulation: stepped by its exact solution; Model Exchange)" version="0.1.0" copyright="Copyright (c) 2026 The hydraulic-servo-fmu authors" license="MIT OR Apache-2.0; texts in documentation/licenses/" generationTool="hydraulic-servo-fmu cargo-fmu 0.1.0" generationDateAndTime="1980-01-01T00:00:00Z" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Dahlquist" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="Dahlquist" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events: initialization, solver statistics, state save/restore."/>
    <Category name="logStatusWarning" description="Warnings: conditions that do not stop the computation (the call returns OK) and degraded results (the call returns Warning)."/>
    <Category name="logStatusDiscard" description="Calls that returned Discard."/>
    <Category name="logStatusError" description="Calls that returned Error."/>
    <Category name="logStatusFatal" description="Calls that returned Fatal."/>
    <Category name="logAll" description="Everything, including every FMI call."/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" tolerance="1e-6" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" description="Decay rate (&gt;= 0)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="x_start" valueReference="1" description="Initial value of x" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="2" description="The state x = x_start*exp(-k*t)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="steps" valueReference="3" description="Communication steps since initialization" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="4" description="The state derivative der(x) = -k*x" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="3"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="5" dependencies="3" dependenciesKind="dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="1 2" dependenciesKind="dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
