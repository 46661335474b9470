<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="inflow" guid="{a0bdf278-add8-576f-9d9c-29c594bc8a7d}" description="Periodic inflow waveform: the seed's half-sine (5 L/min, 67 bpm, systole a third of the cycle) or a table" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="inflow" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="cm3/s">
      <BaseUnit m="3" s="-1" factor="0.000001"/>
    </Unit>
    <Unit name="cm3/s2">
      <BaseUnit m="3" s="-2" factor="0.000001"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the computation goes on but something is not quite right"/>
    <Category name="logStatusError" description="Errors: why a call returned fmi2Error (bad parameter, illegal call sequence, NaN input)"/>
    <Category name="logStatusFatal" description="Fatal errors: a panic inside the model"/>
    <Category name="logEvents" description="Initialization, parameter summary, resets and state restores"/>
    <Category name="logCalls" description="Every FMI call with its arguments (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="2.6865671641791047" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="flow" valueReference="0" description="Inflow at the communication point" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm3/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate" valueReference="1" description="dQ/dt at the communication point (for a Womersley inlet profile)" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm3/s2"/>
    </ScalarVariable>
    <ScalarVariable name="cardiac_output" valueReference="2" description="Mean flow over a cycle (mode 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm3/s" min="0" start="83.33333333333333"/>
    </ScalarVariable>
    <ScalarVariable name="heart_rate" valueReference="3" description="Heart rate in beats per minute; the period is 60/heart_rate s" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" start="67"/>
    </ScalarVariable>
    <ScalarVariable name="systolic_fraction" valueReference="4" description="Fraction of the cycle in systole (mode 0)" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" max="1" start="0.3333333333333333"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" description="0 = half-sine waveform, 1 = periodic table from resources, 2 = sinusoid" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="mean" valueReference="5" description="Mean flow of the sinusoid (mode 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm3/s" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude" valueReference="6" description="Amplitude of the sinusoid (mode 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm3/s" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="frequency" valueReference="7" description="Frequency of the sinusoid (mode 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="table" valueReference="0" description="Table file in the FMU's resources folder (mode 1), header phase,flow" causality="parameter" variability="fixed" initial="exact">
      <String start="inflow.csv"/>
    </ScalarVariable>
    <ScalarVariable name="interpolation" valueReference="1" description="Table interpolation: 0 = linear, 1 = Fourier" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
