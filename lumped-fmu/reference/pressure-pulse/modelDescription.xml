<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="pressure-pulse" guid="{03c0417b-ae28-520a-91c9-1f350ac48ecf}" description="A pressure held for a given time then released (default 1.3332e4 dyn/cm2 for 3 ms)" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="pressure_pulse" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="dyn/cm2">
      <BaseUnit kg="1" m="-1" s="-2" factor="0.1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the computation goes on but something is not quite right"/>
    <Category name="logStatusError" description="Errors: why a call returned fmi2Error (bad parameter, illegal call sequence, NaN input)"/>
    <Category name="logStatusFatal" description="Fatal errors: a panic inside the model"/>
    <Category name="logEvents" description="Initialization, parameter summary, resets and state restores"/>
    <Category name="logCalls" description="Every FMI call with its arguments (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.02" stepSize="0.0001"/>
  <ModelVariables>
    <ScalarVariable name="pressure" valueReference="0" description="Pressure at the communication point" causality="output" variability="continuous" initial="calculated">
      <Real unit="dyn/cm2"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude" valueReference="1" description="Pressure while the pulse is on" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn/cm2" start="13332"/>
    </ScalarVariable>
    <ScalarVariable name="duration" valueReference="2" description="How long the pulse lasts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0.003"/>
    </ScalarVariable>
    <ScalarVariable name="onset" valueReference="3" description="Time the pulse starts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="shape" valueReference="0" description="0 = rectangular (held, then released), 1 = raised cosine" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
