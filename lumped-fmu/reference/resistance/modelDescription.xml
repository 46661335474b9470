<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="resistance" guid="{1827f2a7-f49b-5811-ab28-375252da3d7a}" description="Resistance outlet: P = Pd + R Q" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="resistance" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="cm3/s">
      <BaseUnit m="3" s="-1" factor="0.000001"/>
    </Unit>
    <Unit name="dyn.s/cm5">
      <BaseUnit kg="1" m="-4" s="-1" factor="100000"/>
    </Unit>
    <Unit name="dyn/cm2">
      <BaseUnit kg="1" m="-1" s="-2" factor="0.1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the computation goes on but something is not quite right"/>
    <Category name="logStatusError" description="Errors: why a call returned fmi2Error (bad parameter, illegal call sequence, NaN input)"/>
    <Category name="logStatusFatal" description="Fatal errors: a panic inside the model"/>
    <Category name="logEvents" description="Initialization, parameter summary, resets and state restores"/>
    <Category name="logCalls" description="Every FMI call with its arguments (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="flow" valueReference="0" description="Flow entering the outlet (positive leaving the upstream domain)" causality="input" variability="continuous">
      <Real unit="cm3/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pressure" valueReference="1" description="Pressure at the outlet" causality="output" variability="continuous" initial="calculated">
      <Real unit="dyn/cm2"/>
    </ScalarVariable>
    <ScalarVariable name="dP_dQ" valueReference="2" description="Derivative of the last step's map: d pressure(tc+h) / d flow(tc+h); before the first step its h -&gt; 0 limit" causality="output" variability="continuous" initial="calculated">
      <Real unit="dyn.s/cm5"/>
    </ScalarVariable>
    <ScalarVariable name="R" valueReference="3" description="Resistance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn.s/cm5" min="0" start="1000"/>
    </ScalarVariable>
    <ScalarVariable name="Pd" valueReference="4" description="Distal (venous) pressure" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn/cm2" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1"/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
