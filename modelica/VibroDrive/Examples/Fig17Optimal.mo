within VibroDrive.Examples;
model Fig17Optimal "Fig. 17, k = 0.25, optimal phases phi0 = {0, 0, 3.1}"
  extends VibroDrive.ThreeModuleSystem(phi0 = {0, 0, 3.1});
  annotation (
    experiment(StartTime = 0, StopTime = 200, Tolerance = 1e-8),
    Documentation(info = "<html>
<p>Module 3 almost in anti-phase with modules 1 and 2: the first elastic mode is excited
near resonance (Omega = 1.1) and the chain drifts much faster than with equal phases.
200 s of dimensional time is 2000 units of the paper's dimensionless time (t* = 10 t).</p>
</html>"));
end Fig17Optimal;
