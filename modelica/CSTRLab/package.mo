package CSTRLab "Laboratory cooled CSTR: exothermic H2O2 decomposition (Kozka and Mikles)"

  record ReactorParameters "Calibrated default parameter set (docs/method.md section 1)"
    // Provenance: the paper's own values (its ref. [10]) are not available. V, A and the valve
    // range are the paper's; alpha and E are calibrated so that the 303.15 K steady state needs a
    // coolant flow well inside the valve range, 306.15 K is reachable without steady-state
    // saturation, and the loop settles in the order of 1e3 s as in the paper.
    parameter Real V(unit = "m3") = 0.95e-3 "Reactor liquid volume (paper)";
    parameter Real A(unit = "m2") = 0.065 "Heat-transfer area of the cooling coil (paper)";
    parameter Real V_CH(unit = "m3") = 0.2e-3 "Coolant-side volume of the coil";
    parameter Real rho(unit = "kg/m3") = 1000 "Density of the reacting mixture (water)";
    parameter Real c_p(unit = "J/(kg.K)") = 4180 "Heat capacity of the reacting mixture (water)";
    parameter Real rho_CH(unit = "kg/m3") = 1000 "Density of the coolant (water)";
    parameter Real c_pCH(unit = "J/(kg.K)") = 4180 "Heat capacity of the coolant (water)";
    parameter Real alpha(unit = "W/(m2.K)") = 700 "Heat-transfer coefficient (calibrated)";
    parameter Real k_s = 0 "Relative heat loss to the surroundings (off by default)";
    parameter Real T_out(unit = "K") = 298.15 "Temperature of the surroundings";
    parameter Real q_A(unit = "m3/s") = 3.5e-6 "H2O2 feed flow";
    parameter Real q_B(unit = "m3/s") = 0.5e-6 "Catalyst (K2Cr2O7) feed flow";
    parameter Real c_AV(unit = "mol/m3") = 8000 / 7 "H2O2 inlet concentration (1000 mol/m3 after mixing)";
    parameter Real c_BV(unit = "mol/m3") = 8 "Catalyst inlet concentration (1 mol/m3 after mixing)";
    parameter Real z1 = 1 "Reaction order in H2O2";
    parameter Real z2 = 1 "Reaction order in the catalyst";
    parameter Real k(unit = "m3/(mol.s)") = 1.19e-3 "Rate constant at T_0";
    parameter Real E(unit = "J/mol") = 40e3 "Activation energy (calibrated; calorimetry gives about 55 kJ/mol)";
    parameter Real dH_neg(unit = "J/mol") = 98e3 "Reaction enthalpy -dH (calorimetry gives about 94 kJ/mol)";
    parameter Real T_0(unit = "K") = 298.15 "Reference temperature of k";
    parameter Real R(unit = "J/(mol.K)") = 8.314462618 "Gas constant";
    parameter Real T_V(unit = "K") = 298.15 "Feed temperature";
    parameter Real T_CHV(unit = "K") = 288.15 "Coolant inlet temperature";
    parameter Real q_CH_min(unit = "m3/s") = 0 "Valve fully closed";
    parameter Real q_CH_max(unit = "m3/s") = 2.33e-6 "Valve fully open (paper: valve saturation)";
  end ReactorParameters;

  model Reactor "Cooled CSTR, eqs. (1)-(3) of docs/method.md, with a saturated coolant valve"
    extends ReactorParameters;
    parameter Real T_op(unit = "K") = 303.15 "Temperature of the steady state the start values are derived at";
    // Start values: the steady state at T = T_op, solved in closed form from (1)-(3) with
    // der(.) = 0. The closed form of c_A needs z1 = 1 (the default); for other orders the
    // start values are still a consistent first guess, not a steady state.
    final parameter Real q_op(unit = "m3/s") = q_A + q_B "Total feed flow";
    final parameter Real c_B_op(unit = "mol/m3") = c_BV * q_B / q_op "Catalyst concentration after mixing";
    final parameter Real e_op = exp(E * (T_op - T_0) / (R * T_op * T_0)) "Arrhenius factor at T_op";
    final parameter Real c_A_op(unit = "mol/m3") = q_A * c_AV / (q_op + 2 * V * k * c_B_op ^ z2 * e_op) "Steady c_A at T_op, from (1)";
    final parameter Real nu_op(unit = "mol/(m3.s)") = k * c_A_op ^ z1 * c_B_op ^ z2 * e_op "Reaction rate at T_op";
    final parameter Real T_CH_op(unit = "K") = T_op - (dH_neg * 2 * nu_op / (rho * c_p) + q_op / V * (T_V - T_op) - k_s * A * alpha / (rho * c_p * V) * (T_op - T_out)) * rho * c_p * V / (A * alpha) "Steady coolant temperature at T_op, from (2)";
    final parameter Real q_CH_op(unit = "m3/s") = A * alpha * (T_op - T_CH_op) / (rho_CH * c_pCH * (T_CH_op - T_CHV)) "Steady coolant flow at T_op, from (3)";

    input Real q_CH_cmd(unit = "m3/s", start = q_CH_op) "Commanded coolant flow (valve set point)";
    output Real T(unit = "K", start = T_op, fixed = true) "Reactor temperature";
    output Real T_CH(unit = "K", start = T_CH_op, fixed = true) "Coolant temperature in the coil";
    output Real c_A(unit = "mol/m3", start = c_A_op, fixed = true) "H2O2 concentration";
    output Real q_CH(unit = "m3/s") "Applied coolant flow, after valve saturation";
    Real c_B(unit = "mol/m3") "Catalyst concentration";
    Real nu(unit = "mol/(m3.s)") "Reaction rate";
  equation
    q_CH = min(max(q_CH_cmd, q_CH_min), q_CH_max);
    c_B = c_BV * q_B / (q_A + q_B);
    nu = k * c_A ^ z1 * c_B ^ z2 * exp(E * (T - T_0) / (R * T * T_0));
    der(c_A) = (q_A * c_AV - (q_A + q_B) * c_A) / V - 2 * nu;
    der(T) = dH_neg * 2 * nu / (rho * c_p) + (q_A + q_B) / V * (T_V - T) - A * alpha / (rho * c_p * V) * (T - T_CH) - k_s * A * alpha / (rho * c_p * V) * (T - T_out);
    der(T_CH) = q_CH / V_CH * (T_CHV - T_CH) + A * alpha / (rho_CH * c_pCH * V_CH) * (T - T_CH);
    annotation(experiment(StartTime = 0, StopTime = 3000, Tolerance = 1e-8, Interval = 1));
  end Reactor;

  model ReactorSteadyInit "The reactor as another exporter would ship it: other names and units, initialised at the steady state of its input"
    // The same plant as Reactor (docs/method.md eqs. 1-3) with the names and units of another
    // vendor: coolant command F_cool and applied flow F_applied in l/min, temperature theta in
    // degC. Its initial equations put it at the steady state of whatever coolant command it sees
    // during initialisation; the input's start value (1 cm3/s) is NOT the operating point
    // (about 1.5 cm3/s at 303.15 K), so a master that sets its inputs only after initialisation
    // starts every record about 2 K off.
    extends ReactorParameters;
    input Real F_cool(unit = "l/min", start = 0.06) "Coolant flow command (valve set point)";
    output Real theta(unit = "degC") "Reactor temperature";
    output Real theta_coil(unit = "degC") "Coolant temperature in the coil";
    output Real F_applied(unit = "l/min") "Applied coolant flow, after valve saturation";
    Real T(unit = "K", start = 303.15) "Reactor temperature (state)";
    Real T_CH(unit = "K", start = 301.3) "Coolant temperature (state)";
    Real c_A(unit = "mol/m3", start = 575) "H2O2 concentration (state)";
    Real q_CH(unit = "m3/s") "Applied coolant flow";
    Real c_B(unit = "mol/m3") "Catalyst concentration";
    Real nu(unit = "mol/(m3.s)") "Reaction rate";
  initial equation
    der(c_A) = 0;
    der(T) = 0;
    der(T_CH) = 0;
  equation
    q_CH = min(max(F_cool / 60000, q_CH_min), q_CH_max);
    c_B = c_BV * q_B / (q_A + q_B);
    nu = k * c_A ^ z1 * c_B ^ z2 * exp(E * (T - T_0) / (R * T * T_0));
    der(c_A) = (q_A * c_AV - (q_A + q_B) * c_A) / V - 2 * nu;
    der(T) = dH_neg * 2 * nu / (rho * c_p) + (q_A + q_B) / V * (T_V - T) - A * alpha / (rho * c_p * V) * (T - T_CH) - k_s * A * alpha / (rho * c_p * V) * (T - T_out);
    der(T_CH) = q_CH / V_CH * (T_CHV - T_CH) + A * alpha / (rho_CH * c_pCH * V_CH) * (T - T_CH);
    theta = T - 273.15;
    theta_coil = T_CH - 273.15;
    F_applied = q_CH * 60000;
    annotation(experiment(StartTime = 0, StopTime = 3000, Tolerance = 1e-8, Interval = 1));
  end ReactorSteadyInit;
end CSTRLab;
