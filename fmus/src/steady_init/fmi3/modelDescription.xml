<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="CSTRLab_ReactorSteadyInit"
  generationTool="Rumoca"
  instantiationToken="00689cb1-eea8-578f-92f7-e630ca7fb3b6">
  <ModelExchange modelIdentifier="Rumoca_00689cb1_eea8_578f_92f7_e630ca7fb3b6" canGetAndSetFMUState="true"/>
  <CoSimulation modelIdentifier="Rumoca_00689cb1_eea8_578f_92f7_e630ca7fb3b6" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"/>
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
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="V" valueReference="1" causality="parameter" variability="tunable" initial="exact" start="0.00095" description="Reactor liquid volume (paper)">
    </Float64>
    <Float64 name="A" valueReference="2" causality="parameter" variability="tunable" initial="exact" start="0.065" description="Heat-transfer area of the cooling coil (paper)">
    </Float64>
    <Float64 name="V_CH" valueReference="3" causality="parameter" variability="tunable" initial="exact" start="0.0002" description="Coolant-side volume of the coil">
    </Float64>
    <Float64 name="rho" valueReference="4" causality="parameter" variability="tunable" initial="exact" start="1000.0" description="Density of the reacting mixture (water)">
    </Float64>
    <Float64 name="c_p" valueReference="5" causality="parameter" variability="tunable" initial="exact" start="4180.0" description="Heat capacity of the reacting mixture (water)">
    </Float64>
    <Float64 name="rho_CH" valueReference="6" causality="parameter" variability="tunable" initial="exact" start="1000.0" description="Density of the coolant (water)">
    </Float64>
    <Float64 name="c_pCH" valueReference="7" causality="parameter" variability="tunable" initial="exact" start="4180.0" description="Heat capacity of the coolant (water)">
    </Float64>
    <Float64 name="alpha" valueReference="8" causality="parameter" variability="tunable" initial="exact" start="700.0" description="Heat-transfer coefficient (calibrated)">
    </Float64>
    <Float64 name="k_s" valueReference="9" causality="parameter" variability="tunable" initial="exact" start="0.0" description="Relative heat loss to the surroundings (off by default)">
    </Float64>
    <Float64 name="T_out" valueReference="10" causality="parameter" variability="tunable" initial="exact" start="298.15" description="Temperature of the surroundings">
    </Float64>
    <Float64 name="q_A" valueReference="11" causality="parameter" variability="tunable" initial="exact" start="0.0000035" description="H2O2 feed flow">
    </Float64>
    <Float64 name="q_B" valueReference="12" causality="parameter" variability="tunable" initial="exact" start="0.0000005" description="Catalyst (K2Cr2O7) feed flow">
    </Float64>
    <Float64 name="c_AV" valueReference="13" causality="parameter" variability="tunable" initial="exact" start="1142.857142857143" description="H2O2 inlet concentration (1000 mol/m3 after mixing)">
    </Float64>
    <Float64 name="c_BV" valueReference="14" causality="parameter" variability="tunable" initial="exact" start="8.0" description="Catalyst inlet concentration (1 mol/m3 after mixing)">
    </Float64>
    <Float64 name="z1" valueReference="15" causality="parameter" variability="tunable" initial="exact" start="1.0" description="Reaction order in H2O2">
    </Float64>
    <Float64 name="z2" valueReference="16" causality="parameter" variability="tunable" initial="exact" start="1.0" description="Reaction order in the catalyst">
    </Float64>
    <Float64 name="k" valueReference="17" causality="parameter" variability="tunable" initial="exact" start="0.00119" description="Rate constant at T_0">
    </Float64>
    <Float64 name="E" valueReference="18" causality="parameter" variability="tunable" initial="exact" start="40000.0" description="Activation energy (calibrated; calorimetry gives about 55 kJ/mol)">
    </Float64>
    <Float64 name="dH_neg" valueReference="19" causality="parameter" variability="tunable" initial="exact" start="98000.0" description="Reaction enthalpy -dH (calorimetry gives about 94 kJ/mol)">
    </Float64>
    <Float64 name="T_0" valueReference="20" causality="parameter" variability="tunable" initial="exact" start="298.15" description="Reference temperature of k">
    </Float64>
    <Float64 name="R" valueReference="21" causality="parameter" variability="tunable" initial="exact" start="8.314462618" description="Gas constant">
    </Float64>
    <Float64 name="T_V" valueReference="22" causality="parameter" variability="tunable" initial="exact" start="298.15" description="Feed temperature">
    </Float64>
    <Float64 name="T_CHV" valueReference="23" causality="parameter" variability="tunable" initial="exact" start="288.15" description="Coolant inlet temperature">
    </Float64>
    <Float64 name="q_CH_min" valueReference="24" causality="parameter" variability="tunable" initial="exact" start="0.0" description="Valve fully closed">
    </Float64>
    <Float64 name="q_CH_max" valueReference="25" causality="parameter" variability="tunable" initial="exact" start="0.00000233" description="Valve fully open (paper: valve saturation)">
    </Float64>
    <Float64 name="F_cool" valueReference="26" causality="input" variability="continuous" start="0.06" description="Coolant flow command (valve set point)">
    </Float64>
    <Float64 name="theta" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Reactor temperature">
    </Float64>
    <Float64 name="theta_coil" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Coolant temperature in the coil">
    </Float64>
    <Float64 name="F_applied" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Applied coolant flow, after valve saturation">
    </Float64>
    <Float64 name="T" valueReference="30" causality="local" variability="continuous" initial="approx" start="303.15" description="Reactor temperature (state)">
    </Float64>
    <Float64 name="T_CH" valueReference="31" causality="local" variability="continuous" initial="approx" start="301.3" description="Coolant temperature (state)">
    </Float64>
    <Float64 name="c_A" valueReference="32" causality="local" variability="continuous" initial="approx" start="575.0" description="H2O2 concentration (state)">
    </Float64>
    <Float64 name="q_CH" valueReference="33" causality="local" variability="continuous" initial="calculated" description="Applied coolant flow">
    </Float64>
    <Float64 name="c_B" valueReference="34" causality="local" variability="continuous" initial="calculated" description="Catalyst concentration">
    </Float64>
    <Float64 name="nu" valueReference="35" causality="local" variability="continuous" initial="calculated" description="Reaction rate">
    </Float64>
    <Float64 name="der(T)" valueReference="36" causality="local" variability="continuous" initial="calculated" derivative="30">
    </Float64>
    <Float64 name="der(T_CH)" valueReference="37" causality="local" variability="continuous" initial="calculated" derivative="31">
    </Float64>
    <Float64 name="der(c_A)" valueReference="38" causality="local" variability="continuous" initial="calculated" derivative="32">
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="27"/>
    <Output valueReference="28"/>
    <Output valueReference="29"/>
    <ContinuousStateDerivative valueReference="36"/>
    <ContinuousStateDerivative valueReference="37"/>
    <ContinuousStateDerivative valueReference="38"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
  </ModelStructure>
</fmiModelDescription>
