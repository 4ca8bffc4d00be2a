within VibroDrive.Examples;
model TowedPayload "The optimal gait towing a sledge on a spring-damper tether: the monolithic reference of the two-FMU co-simulation"
  import SI = VibroDrive.Units;
  parameter SI.Mass m_s = 1.0 "mass of the sledge";
  parameter SI.CoefficientOfFriction mu_s = 0.3 "Coulomb friction coefficient of the sledge";
  parameter SI.TranslationalSpringConstant k_t = 5 "tether stiffness";
  parameter Real d_t(unit = "N.s/m") = 0.5 "tether damping";
  parameter SI.Angle phi0_3 = 3.1 "initial phase of module 3 (the paper's optimal gait)";
  VibroDrive.ThreeModuleSystem robot(phi0 = {0, 0, phi0_3}) "the robot";
  // A module without internal mass (m = 0, b = 0) is a sledge with symmetric Coulomb friction
  VibroDrive.Module sledge(M = m_s, m = 0, b = 0, omega = robot.omega, f_plus = mu_s, f_minus = mu_s,
    g = robot.g) "the towed payload";
  SI.Force T "tether force on the sledge (its reaction -T acts on the last module)";
equation
  T = k_t*(robot.module[robot.N].x - sledge.x) + d_t*(robot.module[robot.N].v - sledge.v);
  sledge.F_spring = T;
  sledge.F_ext = 0;
  sledge.delta_omega = 0;
  robot.F_ext = {0, 0, -T};
  robot.delta_omega = {0, 0, 0};
  annotation (
    experiment(StartTime = 0, StopTime = 10, Tolerance = 1e-10),
    Documentation(info = "<html>
<p>The same physics as build/TowedPayload.fmu coupled to the robot FMU (results/COUPLING.md),
in one model: the tether force is exact at every instant instead of held over a
communication step.</p>
</html>"));
end TowedPayload;
