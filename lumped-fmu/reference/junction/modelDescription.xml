<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="junction" guid="{e9a014d8-25a6-537c-acde-10f2417af7cf}" description="A branching point of 1D vessels: the side branch takes the flow the trunk does not carry on" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="junction" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="cm3/s">
      <BaseUnit m="3" s="-1" factor="0.000001"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: the computation goes on but something is not quite right"/>
    <Category name="logStatusError" description="Errors: why a call returned fmi2Error (bad parameter, illegal call sequence, NaN input)"/>
    <Category name="logStatusFatal" description="Fatal errors: a panic inside the model"/>
    <Category name="logEvents" description="Initialization, parameter summary, resets and state restores"/>
    <Category name="logCalls" description="Every FMI call with its arguments (verbose)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="inflow" valueReference="0" description="Flow arriving from the parent vessel (its outlet flow)" causality="input" variability="continuous">
      <Real unit="cm3/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="outflow" valueReference="1" description="Flow going on into the daughter trunk (its inlet flow)" causality="input" variability="continuous">
      <Real unit="cm3/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="branch.flow" valueReference="2" description="Flow leaving through the side branch" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm3/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
