<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="heart-motion" guid="{cebb4fa2-5d93-5fa7-812a-2e5613852607}" description="Rigid motion of the aortic-root ring from a periodic table of phases (translation, rotation vector, rates)" version="0.1.0" generationTool="fsi-arteries model-description 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="heart_motion" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="cm">
      <BaseUnit m="1" factor="0.01"/>
    </Unit>
    <Unit name="cm/s">
      <BaseUnit m="1" s="-1" factor="0.01"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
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
  <DefaultExperiment startTime="0" stopTime="0.8955223880597015" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="root.translation[1]" valueReference="0" description="Translation of the rotation centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="root.translation[2]" valueReference="1" description="Translation of the rotation centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="root.translation[3]" valueReference="2" description="Translation of the rotation centre" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation[1]" valueReference="3" description="Rotation vector (axis times angle)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation[2]" valueReference="4" description="Rotation vector (axis times angle)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation[3]" valueReference="5" description="Rotation vector (axis times angle)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="root.translation_rate[1]" valueReference="6" description="Time derivative of root.translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.translation_rate[2]" valueReference="7" description="Time derivative of root.translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.translation_rate[3]" valueReference="8" description="Time derivative of root.translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation_rate[1]" valueReference="9" description="Time derivative of root.rotation" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation_rate[2]" valueReference="10" description="Time derivative of root.rotation" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.rotation_rate[3]" valueReference="11" description="Time derivative of root.rotation" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="root.center[1]" valueReference="12" description="Current position of the rotation centre, center + translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="root.center[2]" valueReference="13" description="Current position of the rotation centre, center + translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="root.center[3]" valueReference="14" description="Current position of the rotation centre, center + translation" causality="output" variability="continuous" initial="calculated">
      <Real unit="cm"/>
    </ScalarVariable>
    <ScalarVariable name="period" valueReference="15" description="Cardiac period" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" start="0.8955223880597015"/>
    </ScalarVariable>
    <ScalarVariable name="center[1]" valueReference="16" description="Rotation centre in the reference configuration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="center[2]" valueReference="17" description="Rotation centre in the reference configuration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="center[3]" valueReference="18" description="Rotation centre in the reference configuration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="cm" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="interpolation" valueReference="0" description="0 = linear, 1 = Fourier" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="table" valueReference="0" description="Table file in the FMU's resources folder, header phase,tx,ty,tz,rx,ry,rz" causality="parameter" variability="fixed" initial="exact">
      <String start="heart-motion.csv"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
