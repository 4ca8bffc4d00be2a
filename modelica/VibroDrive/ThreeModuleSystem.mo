within VibroDrive;
model ThreeModuleSystem "Chain of N (default 3) vibration-driven modules joined by linear springs (Fang & Xu 2012)"
  import SI = VibroDrive.Units;

  parameter Integer N = 3 "number of modules in the chain";
  parameter SI.Mass M = 1.0 "mass of each module's body";
  parameter SI.Mass m = 0.3 "internal mass of each module";
  parameter SI.TranslationalSpringConstant c = 130 "spring stiffness between neighbouring bodies";
  parameter SI.Length b = 1.0 "amplitude of internal-mass motion";
  parameter SI.AngularVelocity omega = 11 "excitation angular frequency";
  parameter SI.Angle phi0[N] = {0, 0, 0} "initial phase of each internal mass";
  parameter SI.CoefficientOfFriction f_plus = 0.1 "forward friction coefficient";
  parameter SI.CoefficientOfFriction f_minus = 0.4 "backward friction coefficient";
  parameter SI.Acceleration g = 10 "gravitational acceleration (10 reproduces the paper's eps = 0.0213)";
  parameter SI.DimensionlessRatio tolerance = 1e-8 "relative tolerance of the FMU's co-simulation solver; not used by Modelica tools";
  parameter SI.Velocity v_eps = 1e-10 "velocity margin of the rest-arrival event indicators; unused in Modelica";

  Module module[N](
    each M = M,
    each m = m,
    each b = b,
    each omega = omega,
    each f_plus = f_plus,
    each f_minus = f_minus,
    each g = g,
    phi0 = phi0) "the modules, numbered along the chain";

  input SI.Force F_ext[N](each start = 0) "external force on each body (a load, a tether, a slope)";
  input SI.AngularVelocity delta_omega[N](each start = 0) "offset of each module's drive frequency: module i is driven at omega + delta_omega[i]";

  output SI.Length X "position of the centre of mass of the bodies";
  output SI.Velocity V "velocity of the centre of mass of the bodies";
  output SI.Length eta[N - 1] "spring elongation, eta[j] = module[j+1].x - module[j].x";
  output SI.Energy W_friction(start = 0, fixed = true) "cumulative friction dissipation";
  output SI.Energy W_actuator(start = 0, fixed = true) "cumulative actuator work";
  output SI.Energy W_external(start = 0, fixed = true) "cumulative work of the external forces F_ext";

equation
  // End modules are written separately rather than with an if-expression over i:
  // rumoca 0.10.2 evaluates array indices in both branches of an if-expression,
  // so module[i-1] with i = 1 would be out of range.
  module[1].F_spring = c*(module[2].x - module[1].x);
  for i in 2:N - 1 loop
    module[i].F_spring = c*(module[i + 1].x - module[i].x) - c*(module[i].x - module[i - 1].x);
  end for;
  module[N].F_spring = -c*(module[N].x - module[N - 1].x);

  for i in 1:N loop
    module[i].F_ext = F_ext[i];
    module[i].delta_omega = delta_omega[i];
  end for;

  for j in 1:N - 1 loop
    eta[j] = module[j + 1].x - module[j].x;
  end for;

  X = sum(module[i].x for i in 1:N)/N;
  V = sum(module[i].v for i in 1:N)/N;
  der(W_friction) = sum(module[i].P_friction for i in 1:N);
  der(W_actuator) = sum(module[i].P_actuator for i in 1:N);
  der(W_external) = sum(F_ext[i]*module[i].v for i in 1:N);

  annotation (Documentation(info = "<html>
<p>N identical modules (<code>VibroDrive.Module</code>) on a line, neighbouring bodies joined
by springs of stiffness <code>c</code>:</p>
<pre>
  (M+m) x1'' = m b omega^2 sin(omega t + phi0[1]) + c (x2 - x1)             - R1
  (M+m) x2'' = m b omega^2 sin(omega t + phi0[2]) + c (x3 - x2) - c (x2 - x1) - R2
  (M+m) x3'' = m b omega^2 sin(omega t + phi0[3])             - c (x3 - x2) - R3
</pre>
<p>All modules start at rest at x = 0. Defaults are the paper's examples (48)&ndash;(51) with
k = f_plus/f_minus = 0.25 and g = 10 m/s<sup>2</sup>, which give its eps = 0.0213, beta = 5.77,
Omega = 1.1. Dimensionless time is t* = t*sqrt(c/(M+m)) = 10 t.</p>
<p>Outputs: centre of mass <code>X</code>, its velocity <code>V</code>, spring elongations
<code>eta</code>, and the energy accumulators <code>W_friction</code> and <code>W_actuator</code>
(their difference is the change of kinetic plus spring energy).</p>
<p>Inputs for coupling (both start at 0): an external force <code>F_ext[i]</code> on body i,
which enters the resultant F and so the stick test, and a drive-frequency offset
<code>delta_omega[i]</code>: module i's drive phase obeys
<code>der(theta) = omega + delta_omega[i]</code>, so running one drive faster for a while
shifts its phase (the gait). <code>W_external</code> is the work of the external forces:
<code>W_actuator + W_external - W_friction</code> is the change of kinetic plus spring energy.</p>
<p><code>tolerance</code> and <code>v_eps</code> configure the hand-written FMU and have no
effect in a Modelica tool.</p>
</html>"));
end ThreeModuleSystem;
