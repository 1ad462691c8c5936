<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MiuraSheet" guid="{5c7559ef-75a5-bdd7-abbf-09cb45b8fca5}" description="Miura-ori sheet of 3 x 3 units deployed by dragging forces at its four corners" generationTool="membrane 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="MiuraSheet" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="N/mm" factor="0.001"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="MPa" factor="0.000001"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Fidelity">
      <Enumeration>
        <Item name="rigid" value="1" description="rigid panels with crease springs"/>
        <Item name="flexible" value="2" description="ANCF thin plate facets"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="quasistatic" value="1" description="equilibrium for the input held over each step"/>
        <Item name="dynamic" value="2" description="equations of motion integrated over each step"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="initialization, steps and state changes"/>
    <Category name="logStatusWarning" description="warnings"/>
    <Category name="logStatusDiscard" description="steps that could not be completed"/>
    <Category name="logStatusError" description="errors: illegal calls, bad arguments, failed initialization"/>
    <Category name="logAll" description="everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="1e-2"/>
  <ModelVariables>
    <ScalarVariable name="F1" valueReference="1" description="dragging force F1 at the sheet&apos;s corners corner_F and corner_G along the unit&apos;s facet diagonals in the deployment plane; F4 = F1*tan(gamma0/2) at corner_E and corner_H; validated for |value| &lt;= 100 x the full load = 6.345e3 N: a step beyond is discarded (fmi2Discard, state unchanged)" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="2" description="deployment ratio: projected area on the deployment plane / flat area" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="d_e" valueReference="3" description="deployment error: largest distance of the structure from the deployment plane" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta[1]" valueReference="4" description="bilateral fold angle of crease 1, valley from v0 to v1, flat midpoint (-75.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[2]" valueReference="5" description="bilateral fold angle of crease 2, mountain from v1 to v2, flat midpoint (-56.0, -72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[3]" valueReference="6" description="bilateral fold angle of crease 3, mountain from v2 to v3, flat midpoint (-87.1, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[4]" valueReference="7" description="bilateral fold angle of crease 4, valley from v0 to v3, flat midpoint (-106.0, -72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[5]" valueReference="8" description="bilateral fold angle of crease 5, valley from v3 to v4, flat midpoint (-137.1, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[6]" valueReference="9" description="bilateral fold angle of crease 6, mountain from v0 to v5, flat midpoint (-125.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[7]" valueReference="10" description="bilateral fold angle of crease 7, valley from v0 to v7, flat midpoint (-106.0, -121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[8]" valueReference="11" description="bilateral fold angle of crease 8, mountain from v1 to v8, flat midpoint (-56.0, -121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[9]" valueReference="12" description="bilateral fold angle of crease 9, valley from v9 to v10, flat midpoint (25.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[10]" valueReference="13" description="bilateral fold angle of crease 10, mountain from v10 to v11, flat midpoint (44.0, -72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[11]" valueReference="14" description="bilateral fold angle of crease 11, mountain from v11 to v12, flat midpoint (12.9, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[12]" valueReference="15" description="bilateral fold angle of crease 12, valley from v9 to v12, flat midpoint (-6.0, -72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[13]" valueReference="16" description="bilateral fold angle of crease 13, valley from v2 to v12, flat midpoint (-37.1, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[14]" valueReference="17" description="bilateral fold angle of crease 14, mountain from v1 to v9, flat midpoint (-25.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[15]" valueReference="18" description="bilateral fold angle of crease 15, valley from v9 to v13, flat midpoint (-6.0, -121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[16]" valueReference="19" description="bilateral fold angle of crease 16, mountain from v10 to v14, flat midpoint (44.0, -121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[17]" valueReference="20" description="bilateral fold angle of crease 17, valley from v15 to v16, flat midpoint (125.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[18]" valueReference="21" description="bilateral fold angle of crease 18, mountain from v17 to v18, flat midpoint (112.9, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[19]" valueReference="22" description="bilateral fold angle of crease 19, valley from v15 to v18, flat midpoint (94.0, -72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[20]" valueReference="23" description="bilateral fold angle of crease 20, valley from v11 to v18, flat midpoint (62.9, -48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[21]" valueReference="24" description="bilateral fold angle of crease 21, mountain from v10 to v15, flat midpoint (75.0, -97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[22]" valueReference="25" description="bilateral fold angle of crease 22, valley from v15 to v19, flat midpoint (94.0, -121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[23]" valueReference="26" description="bilateral fold angle of crease 23, valley from v21 to v22, flat midpoint (-75.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[24]" valueReference="27" description="bilateral fold angle of crease 24, mountain from v22 to v23, flat midpoint (-56.0, 24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[25]" valueReference="28" description="bilateral fold angle of crease 25, mountain from v23 to v24, flat midpoint (-87.1, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[26]" valueReference="29" description="bilateral fold angle of crease 26, valley from v21 to v24, flat midpoint (-106.0, 24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[27]" valueReference="30" description="bilateral fold angle of crease 27, valley from v24 to v25, flat midpoint (-137.1, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[28]" valueReference="31" description="bilateral fold angle of crease 28, mountain from v21 to v26, flat midpoint (-125.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[29]" valueReference="32" description="bilateral fold angle of crease 29, valley from v3 to v21, flat midpoint (-106.0, -24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[30]" valueReference="33" description="bilateral fold angle of crease 30, mountain from v2 to v22, flat midpoint (-56.0, -24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[31]" valueReference="34" description="bilateral fold angle of crease 31, valley from v27 to v28, flat midpoint (25.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[32]" valueReference="35" description="bilateral fold angle of crease 32, mountain from v28 to v29, flat midpoint (44.0, 24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[33]" valueReference="36" description="bilateral fold angle of crease 33, mountain from v29 to v30, flat midpoint (12.9, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[34]" valueReference="37" description="bilateral fold angle of crease 34, valley from v27 to v30, flat midpoint (-6.0, 24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[35]" valueReference="38" description="bilateral fold angle of crease 35, valley from v23 to v30, flat midpoint (-37.1, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[36]" valueReference="39" description="bilateral fold angle of crease 36, mountain from v22 to v27, flat midpoint (-25.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[37]" valueReference="40" description="bilateral fold angle of crease 37, valley from v12 to v27, flat midpoint (-6.0, -24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[38]" valueReference="41" description="bilateral fold angle of crease 38, mountain from v11 to v28, flat midpoint (44.0, -24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[39]" valueReference="42" description="bilateral fold angle of crease 39, valley from v31 to v32, flat midpoint (125.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[40]" valueReference="43" description="bilateral fold angle of crease 40, mountain from v33 to v34, flat midpoint (112.9, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[41]" valueReference="44" description="bilateral fold angle of crease 41, valley from v31 to v34, flat midpoint (94.0, 24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[42]" valueReference="45" description="bilateral fold angle of crease 42, valley from v29 to v34, flat midpoint (62.9, 48.5) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[43]" valueReference="46" description="bilateral fold angle of crease 43, mountain from v28 to v31, flat midpoint (75.0, 0.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[44]" valueReference="47" description="bilateral fold angle of crease 44, valley from v18 to v31, flat midpoint (94.0, -24.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[45]" valueReference="48" description="bilateral fold angle of crease 45, valley from v35 to v36, flat midpoint (-75.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[46]" valueReference="49" description="bilateral fold angle of crease 46, mountain from v36 to v37, flat midpoint (-56.0, 121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[47]" valueReference="50" description="bilateral fold angle of crease 47, valley from v35 to v38, flat midpoint (-106.0, 121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[48]" valueReference="51" description="bilateral fold angle of crease 48, mountain from v35 to v40, flat midpoint (-125.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[49]" valueReference="52" description="bilateral fold angle of crease 49, valley from v24 to v35, flat midpoint (-106.0, 72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[50]" valueReference="53" description="bilateral fold angle of crease 50, mountain from v23 to v36, flat midpoint (-56.0, 72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[51]" valueReference="54" description="bilateral fold angle of crease 51, valley from v41 to v42, flat midpoint (25.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[52]" valueReference="55" description="bilateral fold angle of crease 52, mountain from v42 to v43, flat midpoint (44.0, 121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[53]" valueReference="56" description="bilateral fold angle of crease 53, valley from v41 to v44, flat midpoint (-6.0, 121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[54]" valueReference="57" description="bilateral fold angle of crease 54, mountain from v36 to v41, flat midpoint (-25.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[55]" valueReference="58" description="bilateral fold angle of crease 55, valley from v30 to v41, flat midpoint (-6.0, 72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[56]" valueReference="59" description="bilateral fold angle of crease 56, mountain from v29 to v42, flat midpoint (44.0, 72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[57]" valueReference="60" description="bilateral fold angle of crease 57, valley from v45 to v46, flat midpoint (125.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[58]" valueReference="61" description="bilateral fold angle of crease 58, valley from v45 to v48, flat midpoint (94.0, 121.3) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[59]" valueReference="62" description="bilateral fold angle of crease 59, mountain from v42 to v45, flat midpoint (75.0, 97.0) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[60]" valueReference="63" description="bilateral fold angle of crease 60, valley from v34 to v45, flat midpoint (94.0, 72.8) mm (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="u1" valueReference="64" description="displacement of corner F along F1 from the rest state (G moves alike)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="u4" valueReference="65" description="displacement of corner E along F4 from the rest state (H moves alike)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="E_crease" valueReference="66" description="energy stored in the creases, relative to the zero-moment angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_strain" valueReference="67" description="strain energy of the facets (0 for rigid panels)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_kinetic" valueReference="68" description="kinetic energy" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_dissipated" valueReference="69" description="energy dissipated since initialization (hard stops; quasi-static steps; flexible dynamics: E_damping + E_num)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_damping" valueReference="70" description="flexible dynamics: energy dissipated by the Rayleigh damping, integrated from v&apos;Cv" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_num" valueReference="71" description="flexible dynamics: numerical dissipation of the integrator, W_ext - dE_strain - dE_crease - E_kinetic - E_damping" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="W_ext" valueReference="72" description="work done by the actuators since initialization" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_vm_max" valueReference="73" description="largest von Mises stress in the facets (0 for rigid panels)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <ScalarVariable name="fidelity" valueReference="74" description="facet model" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="75" description="quasi-static equilibrium per step or dynamics" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Mode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="E" valueReference="76" description="Young&apos;s modulus of the membrane" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" start="4800000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="nu" valueReference="77" description="Poisson&apos;s ratio of the membrane" causality="parameter" variability="fixed" initial="exact">
      <Real start="3e-1"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="78" description="membrane thickness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1e-4"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="79" description="membrane density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="1420.0"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="80" description="crease length (side of the rhombic facets)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5e-2"/>
    </ScalarVariable>
    <ScalarVariable name="gamma0" valueReference="81" description="obtuse sector angle of the facets" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1.8151424220741028e0"/>
    </ScalarVariable>
    <ScalarVariable name="mesh" valueReference="82" description="flexible model: elements along each facet edge" causality="parameter" variability="fixed" initial="exact">
      <Integer start="4"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_crease_grading" valueReference="83" description="flexible model: power grading p &gt;= 1 of the facet meshes towards the creases (node fractions t^p from a crease; 1 = uniform)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="crease_law_file" valueReference="84" description="crease law CSV in the FMU resources (phi in deg, M in N*m/m)" causality="parameter" variability="fixed" initial="exact">
      <String start="crease_law.csv"/>
    </ScalarVariable>
    <ScalarVariable name="tolerance" valueReference="85" description="relative tolerance of equilibrium solves and of the time integrator" causality="parameter" variability="fixed" initial="exact">
      <Real start="1e-10"/>
    </ScalarVariable>
    <ScalarVariable name="max_iterations" valueReference="86" description="maximum Newton iterations per solve" causality="parameter" variability="fixed" initial="exact">
      <Integer start="50"/>
    </ScalarVariable>
    <ScalarVariable name="integrator_tolerance" valueReference="87" description="flexible dynamics: local position error per time step, relative to the structure&apos;s size" causality="parameter" variability="fixed" initial="exact">
      <Real start="1e-4"/>
    </ScalarVariable>
    <ScalarVariable name="spectral_radius" valueReference="88" description="flexible dynamics: generalized-alpha spectral radius at infinite frequency (1 = no numerical dissipation)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9e-1"/>
    </ScalarVariable>
    <ScalarVariable name="rayleigh_alpha" valueReference="89" description="flexible dynamics: mass-proportional Rayleigh damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rayleigh_beta" valueReference="90" description="flexible dynamics: stiffness-proportional Rayleigh damping (tangent at the initial state)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="vtk_directory" valueReference="91" description="flexible model: directory for a ParaView series of the deformed membrane (&lt;instance name&gt;.pvd, a frame per communication point, see vtk_interval); empty: none" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="vtk_interval" valueReference="92" description="least simulated time between two ParaView frames (0: every communication point)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vtk_subdivisions" valueReference="93" description="sample intervals per element edge in the ParaView frames (1 to 16; the ANCF field is cubic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="solver_snaps" valueReference="94" description="snaps in the last communication step: jumps of the flexible quasi-static path to a neighbouring stable equilibrium past a limit point (each is logged, category logEvents, with its input (of the first actuator) and jump); 0 for rigid models and in dynamics" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_iterations" valueReference="95" description="solver iterations of the last communication step (flexible: minimizer iterations quasi-statically, Newton iterations in dynamics; 0 for rigid models)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_increments" valueReference="96" description="solver increments of the last communication step (flexible: path increments quasi-statically, accepted and rejected; time steps in dynamics; 0 for rigid models)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="rho_tolerance" valueReference="97" description="fidelity from a tolerance: when &gt; 0, the model is built with the fidelity, mesh and grading of the cheapest setting whose measured error in rho (from 10% of the load on, against a converged reference) is within it, whatever those parameters are set to (they read back as set); measured on the shipped Miura-ori unit and Z-fold, quasi-static; the choice is logged, and fmi2ExitInitializationMode returns a warning where the data do not apply or no setting meets it (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
