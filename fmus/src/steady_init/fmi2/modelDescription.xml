<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CSTRLab_ReactorSteadyInit"
  generationTool="Rumoca"
  guid="{99d03f96-39a3-57dd-98e2-892c8ed41c93}"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Rumoca_99d03f96_39a3_57dd_98e2_892c8ed41c93">
    <SourceFiles>
      <File name="model.c"/>
      <File name="rmc_rows.c"/>
      <File name="rmc_isolators.c"/>
      <File name="rmc_functions.c"/>
      <File name="rmc_assign.c"/>
      <File name="rmc_jacobian.c"/>
    </SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="Rumoca_99d03f96_39a3_57dd_98e2_892c8ed41c93" canHandleVariableCommunicationStepSize="true">
    <SourceFiles>
      <File name="model.c"/>
      <File name="rmc_rows.c"/>
      <File name="rmc_isolators.c"/>
      <File name="rmc_functions.c"/>
      <File name="rmc_assign.c"/>
      <File name="rmc_jacobian.c"/>
    </SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="error" description="Failures of the generated kernel"/>
    <Category name="projection" description="Algebraic projection sites whose fallback rate exceeds the reporting threshold"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="time" valueReference="0" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="V" valueReference="1" causality="parameter" variability="tunable" initial="exact" description="Reactor liquid volume (paper)">
      <Real start="0.00095"/>
    </ScalarVariable>
    <ScalarVariable name="A" valueReference="2" causality="parameter" variability="tunable" initial="exact" description="Heat-transfer area of the cooling coil (paper)">
      <Real start="0.065"/>
    </ScalarVariable>
    <ScalarVariable name="V_CH" valueReference="3" causality="parameter" variability="tunable" initial="exact" description="Coolant-side volume of the coil">
      <Real start="0.0002"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="4" causality="parameter" variability="tunable" initial="exact" description="Density of the reacting mixture (water)">
      <Real start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="c_p" valueReference="5" causality="parameter" variability="tunable" initial="exact" description="Heat capacity of the reacting mixture (water)">
      <Real start="4180.0"/>
    </ScalarVariable>
    <ScalarVariable name="rho_CH" valueReference="6" causality="parameter" variability="tunable" initial="exact" description="Density of the coolant (water)">
      <Real start="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="c_pCH" valueReference="7" causality="parameter" variability="tunable" initial="exact" description="Heat capacity of the coolant (water)">
      <Real start="4180.0"/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="8" causality="parameter" variability="tunable" initial="exact" description="Heat-transfer coefficient (calibrated)">
      <Real start="700.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_s" valueReference="9" causality="parameter" variability="tunable" initial="exact" description="Relative heat loss to the surroundings (off by default)">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="T_out" valueReference="10" causality="parameter" variability="tunable" initial="exact" description="Temperature of the surroundings">
      <Real start="298.15"/>
    </ScalarVariable>
    <ScalarVariable name="q_A" valueReference="11" causality="parameter" variability="tunable" initial="exact" description="H2O2 feed flow">
      <Real start="0.0000035"/>
    </ScalarVariable>
    <ScalarVariable name="q_B" valueReference="12" causality="parameter" variability="tunable" initial="exact" description="Catalyst (K2Cr2O7) feed flow">
      <Real start="0.0000005"/>
    </ScalarVariable>
    <ScalarVariable name="c_AV" valueReference="13" causality="parameter" variability="tunable" initial="exact" description="H2O2 inlet concentration (1000 mol/m3 after mixing)">
      <Real start="1142.857142857143"/>
    </ScalarVariable>
    <ScalarVariable name="c_BV" valueReference="14" causality="parameter" variability="tunable" initial="exact" description="Catalyst inlet concentration (1 mol/m3 after mixing)">
      <Real start="8.0"/>
    </ScalarVariable>
    <ScalarVariable name="z1" valueReference="15" causality="parameter" variability="tunable" initial="exact" description="Reaction order in H2O2">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="z2" valueReference="16" causality="parameter" variability="tunable" initial="exact" description="Reaction order in the catalyst">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="17" causality="parameter" variability="tunable" initial="exact" description="Rate constant at T_0">
      <Real start="0.00119"/>
    </ScalarVariable>
    <ScalarVariable name="E" valueReference="18" causality="parameter" variability="tunable" initial="exact" description="Activation energy (calibrated; calorimetry gives about 55 kJ/mol)">
      <Real start="40000.0"/>
    </ScalarVariable>
    <ScalarVariable name="dH_neg" valueReference="19" causality="parameter" variability="tunable" initial="exact" description="Reaction enthalpy -dH (calorimetry gives about 94 kJ/mol)">
      <Real start="98000.0"/>
    </ScalarVariable>
    <ScalarVariable name="T_0" valueReference="20" causality="parameter" variability="tunable" initial="exact" description="Reference temperature of k">
      <Real start="298.15"/>
    </ScalarVariable>
    <ScalarVariable name="R" valueReference="21" causality="parameter" variability="tunable" initial="exact" description="Gas constant">
      <Real start="8.314462618"/>
    </ScalarVariable>
    <ScalarVariable name="T_V" valueReference="22" causality="parameter" variability="tunable" initial="exact" description="Feed temperature">
      <Real start="298.15"/>
    </ScalarVariable>
    <ScalarVariable name="T_CHV" valueReference="23" causality="parameter" variability="tunable" initial="exact" description="Coolant inlet temperature">
      <Real start="288.15"/>
    </ScalarVariable>
    <ScalarVariable name="q_CH_min" valueReference="24" causality="parameter" variability="tunable" initial="exact" description="Valve fully closed">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_CH_max" valueReference="25" causality="parameter" variability="tunable" initial="exact" description="Valve fully open (paper: valve saturation)">
      <Real start="0.00000233"/>
    </ScalarVariable>
    <ScalarVariable name="F_cool" valueReference="26" causality="input" variability="continuous" description="Coolant flow command (valve set point)">
      <Real start="0.06"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Reactor temperature">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="theta_coil" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Coolant temperature in the coil">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="F_applied" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Applied coolant flow, after valve saturation">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="T" valueReference="30" causality="local" variability="continuous" initial="approx" description="Reactor temperature (state)">
      <Real start="303.15"/>
    </ScalarVariable>
    <ScalarVariable name="T_CH" valueReference="31" causality="local" variability="continuous" initial="approx" description="Coolant temperature (state)">
      <Real start="301.3"/>
    </ScalarVariable>
    <ScalarVariable name="c_A" valueReference="32" causality="local" variability="continuous" initial="approx" description="H2O2 concentration (state)">
      <Real start="575.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_CH" valueReference="33" causality="local" variability="continuous" initial="calculated" description="Applied coolant flow">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="c_B" valueReference="34" causality="local" variability="continuous" initial="calculated" description="Catalyst concentration">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="nu" valueReference="35" causality="local" variability="continuous" initial="calculated" description="Reaction rate">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="der(T)" valueReference="36" causality="local" variability="continuous" initial="calculated">
      <Real derivative="31"/>
    </ScalarVariable>
    <ScalarVariable name="der(T_CH)" valueReference="37" causality="local" variability="continuous" initial="calculated">
      <Real derivative="32"/>
    </ScalarVariable>
    <ScalarVariable name="der(c_A)" valueReference="38" causality="local" variability="continuous" initial="calculated">
      <Real derivative="33"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
    </Outputs>
    <Derivatives>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
