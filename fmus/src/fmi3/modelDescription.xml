<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="CSTRLab_Reactor"
  generationTool="Rumoca"
  instantiationToken="20876835-b088-5bff-92c9-dbbff31bef6d">
  <ModelExchange modelIdentifier="Rumoca_20876835_b088_5bff_92c9_dbbff31bef6d" canGetAndSetFMUState="true"/>
  <CoSimulation modelIdentifier="Rumoca_20876835_b088_5bff_92c9_dbbff31bef6d" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"/>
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
    <Float64 name="T_op" valueReference="26" causality="parameter" variability="tunable" initial="exact" start="303.15" description="Temperature of the steady state the start values are derived at">
    </Float64>
    <Float64 name="q_op" valueReference="27" causality="calculatedParameter" variability="fixed" initial="calculated" description="Total feed flow">
    </Float64>
    <Float64 name="c_B_op" valueReference="28" causality="calculatedParameter" variability="fixed" initial="calculated" description="Catalyst concentration after mixing">
    </Float64>
    <Float64 name="e_op" valueReference="29" causality="calculatedParameter" variability="fixed" initial="calculated" description="Arrhenius factor at T_op">
    </Float64>
    <Float64 name="c_A_op" valueReference="30" causality="calculatedParameter" variability="fixed" initial="calculated" description="Steady c_A at T_op, from (1)">
    </Float64>
    <Float64 name="nu_op" valueReference="31" causality="calculatedParameter" variability="fixed" initial="calculated" description="Reaction rate at T_op">
    </Float64>
    <Float64 name="T_CH_op" valueReference="32" causality="calculatedParameter" variability="fixed" initial="calculated" description="Steady coolant temperature at T_op, from (2)">
    </Float64>
    <Float64 name="q_CH_op" valueReference="33" causality="calculatedParameter" variability="fixed" initial="calculated" description="Steady coolant flow at T_op, from (3)">
    </Float64>
    <Float64 name="q_CH_cmd" valueReference="34" causality="input" variability="continuous" start="0.000001502939577764871" description="Commanded coolant flow (valve set point)">
    </Float64>
    <Float64 name="T" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Reactor temperature">
    </Float64>
    <Float64 name="T_CH" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Coolant temperature in the coil">
    </Float64>
    <Float64 name="c_A" valueReference="37" causality="output" variability="continuous" initial="calculated" description="H2O2 concentration">
    </Float64>
    <Float64 name="q_CH" valueReference="38" causality="output" variability="continuous" initial="calculated" description="Applied coolant flow, after valve saturation">
    </Float64>
    <Float64 name="c_B" valueReference="39" causality="local" variability="continuous" initial="calculated" description="Catalyst concentration">
    </Float64>
    <Float64 name="nu" valueReference="40" causality="local" variability="continuous" initial="calculated" description="Reaction rate">
    </Float64>
    <Float64 name="der(T)" valueReference="41" causality="local" variability="continuous" initial="calculated" derivative="35">
    </Float64>
    <Float64 name="der(T_CH)" valueReference="42" causality="local" variability="continuous" initial="calculated" derivative="36">
    </Float64>
    <Float64 name="der(c_A)" valueReference="43" causality="local" variability="continuous" initial="calculated" derivative="37">
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="35"/>
    <Output valueReference="36"/>
    <Output valueReference="37"/>
    <Output valueReference="38"/>
    <ContinuousStateDerivative valueReference="41"/>
    <ContinuousStateDerivative valueReference="42"/>
    <ContinuousStateDerivative valueReference="43"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="42"/>
    <InitialUnknown valueReference="43"/>
  </ModelStructure>
</fmiModelDescription>
