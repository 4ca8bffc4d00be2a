within VibroDrive.Examples;
model Fig17Uncontrolled "Fig. 17, k = 0.25, equal phases phi0 = {0, 0, 0}"
  extends VibroDrive.ThreeModuleSystem(phi0 = {0, 0, 0});
  annotation (
    experiment(StartTime = 0, StopTime = 200, Tolerance = 1e-8),
    Documentation(info = "<html>
<p>All internal masses in phase: the three modules move as one rigid body, the springs
stay unstretched, and each module alternates between sliding and sticking. 200 s of
dimensional time is 2000 units of the paper's dimensionless time (t* = 10 t).</p>
</html>"));
end Fig17Uncontrolled;
