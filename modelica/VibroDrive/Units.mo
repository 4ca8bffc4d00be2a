within VibroDrive;
package Units "SI types used by VibroDrive (declared here so that the package needs no Modelica Standard Library)"
  type Mass = Real(final quantity = "Mass", final unit = "kg", min = 0);
  type Length = Real(final quantity = "Length", final unit = "m");
  type Velocity = Real(final quantity = "Velocity", final unit = "m/s");
  type Acceleration = Real(final quantity = "Acceleration", final unit = "m/s2");
  type Force = Real(final quantity = "Force", final unit = "N");
  type Energy = Real(final quantity = "Energy", final unit = "J");
  type Power = Real(final quantity = "Power", final unit = "W");
  type Time = Real(final quantity = "Time", final unit = "s");
  type Angle = Real(final quantity = "Angle", final unit = "rad", displayUnit = "deg");
  type AngularVelocity = Real(final quantity = "AngularVelocity", final unit = "rad/s");
  type TranslationalSpringConstant = Real(final quantity = "TranslationalSpringConstant", final unit = "N/m");
  type CoefficientOfFriction = Real(final quantity = "CoefficientOfFriction", final unit = "1", min = 0);
  type DimensionlessRatio = Real(final unit = "1");
  annotation (Documentation(info = "<html>
<p>Real types with SI units, named as in <code>Modelica.Units.SI</code>, so that models
written against the Modelica Standard Library and against this package read alike.</p>
</html>"));
end Units;
