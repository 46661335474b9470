<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="wk4" guid="{586b5c4e-6bf1-5c96-92a0-c8d093e22e1f}" description="Four-element Windkessel, inertance parallel to Rp (Stergiopulos et al. 1999)" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="wk4" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <Unit name="g/cm4">
      <BaseUnit kg="1" m="-4" factor="100000"/>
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
    <ScalarVariable name="Rp" valueReference="3" description="Proximal resistance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn.s/cm5" min="0" start="500"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="4" description="Inertance, parallel to Rp" causality="parameter" variability="fixed" initial="exact">
      <Real unit="g/cm4" min="0" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="C" valueReference="5" description="Compliance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm5/dyn" min="0" start="0.000095"/>
    </ScalarVariable>
    <ScalarVariable name="Rd" valueReference="6" description="Distal resistance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn.s/cm5" min="0" start="8500"/>
    </ScalarVariable>
    <ScalarVariable name="Pd" valueReference="7" description="Distal (venous) pressure" causality="parameter" variability="fixed" initial="exact">
      <Real unit="dyn/cm2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="P0" valueReference="8" description="Initial pressure across the compliance, Pc(t0)" causality="parameter" variability="fixed" initial="exact">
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
