<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MiuraOri" guid="{c4773aa1-d09a-b08c-07b4-b8c807fe3f52}" description="Miura-ori unit membrane deployed by dragging forces at its corners (Wang et al. 2022)" generationTool="membrane 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="MiuraOri" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <ScalarVariable name="F1" valueReference="1" description="dragging force F1 at corners F and G along the facet diagonals in the deployment plane; F4 = F1*tan(gamma0/2) at E and H; validated for |value| &lt;= 100 x the full load = 1.269e3 N: a step beyond is discarded (fmi2Discard, state unchanged)" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="2" description="deployment ratio: projected area on the deployment plane / flat area" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="d_e" valueReference="3" description="deployment error: largest distance of the structure from the deployment plane" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="theta[1]" valueReference="4" description="bilateral fold angle of crease 1 (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[2]" valueReference="5" description="bilateral fold angle of crease 2 (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[3]" valueReference="6" description="bilateral fold angle of crease 3 (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="theta[4]" valueReference="7" description="bilateral fold angle of crease 4 (pi = flat; length-weighted mean along the crease)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="u1" valueReference="8" description="displacement of corner F along F1 from the rest state (G moves alike)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="u4" valueReference="9" description="displacement of corner E along F4 from the rest state (H moves alike)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="E_crease" valueReference="10" description="energy stored in the creases, relative to the zero-moment angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_strain" valueReference="11" description="strain energy of the facets (0 for rigid panels)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_kinetic" valueReference="12" description="kinetic energy" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_dissipated" valueReference="13" description="energy dissipated since initialization (hard stops; quasi-static steps; flexible dynamics: E_damping + E_num)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_damping" valueReference="14" description="flexible dynamics: energy dissipated by the Rayleigh damping, integrated from v&apos;Cv" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="E_num" valueReference="15" description="flexible dynamics: numerical dissipation of the integrator, W_ext - dE_strain - dE_crease - E_kinetic - E_damping" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="W_ext" valueReference="16" description="work done by the actuators since initialization" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="sigma_vm_max" valueReference="17" description="largest von Mises stress in the facets (0 for rigid panels)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <ScalarVariable name="fidelity" valueReference="18" description="facet model" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Fidelity" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="19" description="quasi-static equilibrium per step or dynamics" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Mode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="E" valueReference="20" description="Young&apos;s modulus of the membrane" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" start="4800000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="nu" valueReference="21" description="Poisson&apos;s ratio of the membrane" causality="parameter" variability="fixed" initial="exact">
      <Real start="3e-1"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="22" description="membrane thickness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1e-4"/>
    </ScalarVariable>
    <ScalarVariable name="density" valueReference="23" description="membrane density" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" start="1420.0"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="24" description="crease length (side of the rhombic facets)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="5e-2"/>
    </ScalarVariable>
    <ScalarVariable name="gamma0" valueReference="25" description="obtuse sector angle of the facets" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1.8151424220741028e0"/>
    </ScalarVariable>
    <ScalarVariable name="mesh" valueReference="26" description="flexible model: elements along each facet edge" causality="parameter" variability="fixed" initial="exact">
      <Integer start="12"/>
    </ScalarVariable>
    <ScalarVariable name="mesh_crease_grading" valueReference="27" description="flexible model: power grading p &gt;= 1 of the facet meshes towards the creases (node fractions t^p from a crease; 1 = uniform)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="crease_law_file" valueReference="28" description="crease law CSV in the FMU resources (phi in deg, M in N*m/m)" causality="parameter" variability="fixed" initial="exact">
      <String start="crease_law.csv"/>
    </ScalarVariable>
    <ScalarVariable name="tolerance" valueReference="29" description="relative tolerance of equilibrium solves and of the time integrator" causality="parameter" variability="fixed" initial="exact">
      <Real start="1e-10"/>
    </ScalarVariable>
    <ScalarVariable name="max_iterations" valueReference="30" description="maximum Newton iterations per solve" causality="parameter" variability="fixed" initial="exact">
      <Integer start="50"/>
    </ScalarVariable>
    <ScalarVariable name="integrator_tolerance" valueReference="31" description="flexible dynamics: local position error per time step, relative to the structure&apos;s size" causality="parameter" variability="fixed" initial="exact">
      <Real start="1e-4"/>
    </ScalarVariable>
    <ScalarVariable name="spectral_radius" valueReference="32" description="flexible dynamics: generalized-alpha spectral radius at infinite frequency (1 = no numerical dissipation)" causality="parameter" variability="fixed" initial="exact">
      <Real start="9e-1"/>
    </ScalarVariable>
    <ScalarVariable name="rayleigh_alpha" valueReference="33" description="flexible dynamics: mass-proportional Rayleigh damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="rayleigh_beta" valueReference="34" description="flexible dynamics: stiffness-proportional Rayleigh damping (tangent at the initial state)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="vtk_directory" valueReference="35" description="flexible model: directory for a ParaView series of the deformed membrane (&lt;instance name&gt;.pvd, a frame per communication point, see vtk_interval); empty: none" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="vtk_interval" valueReference="36" description="least simulated time between two ParaView frames (0: every communication point)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vtk_subdivisions" valueReference="37" description="sample intervals per element edge in the ParaView frames (1 to 16; the ANCF field is cubic)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="solver_snaps" valueReference="38" description="snaps in the last communication step: jumps of the flexible quasi-static path to a neighbouring stable equilibrium past a limit point (each is logged, category logEvents, with its input (of the first actuator) and jump); 0 for rigid models and in dynamics" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_iterations" valueReference="39" description="solver iterations of the last communication step (flexible: minimizer iterations quasi-statically, Newton iterations in dynamics; 0 for rigid models)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="solver_increments" valueReference="40" description="solver increments of the last communication step (flexible: path increments quasi-statically, accepted and rejected; time steps in dynamics; 0 for rigid models)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="rho_tolerance" valueReference="41" description="fidelity from a tolerance: when &gt; 0, the model is built with the fidelity, mesh and grading of the cheapest setting whose measured error in rho (from 10% of the load on, against a converged reference) is within it, whatever those parameters are set to (they read back as set); measured on the shipped Miura-ori unit and Z-fold, quasi-static; the choice is logged, and fmi2ExitInitializationMode returns a warning where the data do not apply or no setting meets it (0: off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="half_model" valueReference="42" description="flexible, quasi-static under force control: 1 = the symmetric half model (the facets on one side of the mirror plane y = 0, where creases x1 and x3 lie): the unit held in z at D as well as at B (the paper holds B alone, which then carries the loads&apos; moment about y and makes the whole unit asymmetric: up to 0.034 in rho and 3.9 deg in the crease angles on 4x4 to 8x8 meshes, p = 3; the half model logs this as a warning at initialization); on the unit held at B and D it equals the whole unit (rho within 1e-6) at 1.3 to 2.7x less cost, and each accepted state is checked for stability against antisymmetric perturbations (symmetry_unstable, logged with its input); 0 = the whole unit" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="symmetry_unstable" valueReference="43" description="half model (half_model = 1): 1 while the state is unstable against antisymmetric perturbations (the whole unit is off the symmetric branch there, and the outputs are of the symmetric branch only; each change is logged with its input); always 0 for the whole unit" causality="output" variability="discrete" initial="calculated">
      <Integer/>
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
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="43"/>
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
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
