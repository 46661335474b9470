<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="rc" guid="{1e2440fa-5efd-52e7-b4bf-b81e571ba79a}" description="Two-element Windkessel: C dP/dt = Q - (P - Pd)/R" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="rc" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="cm3/s">
      <BaseUnit m="3" s="-1" factor="0.000001"/>
    </Unit>
    <Unit name="cm5/dyn">
      <BaseUnit kg="-1" m="4" s="2" factor="0.00001"/>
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
      <Real unit="dyn.s/cm5" min="0" start="9000"/>
    </ScalarVariable>
    <ScalarVariable name="C" valueReference="4" description="Compliance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm5/dyn" min="0" start="0.000095"/>
    </ScalarVariable>
    <ScalarVariable name="Pd" valueReference="5" description="Distal (venous) pressure" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn/cm2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="P0" valueReference="6" description="Initial pressure P(t0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn/cm2" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
