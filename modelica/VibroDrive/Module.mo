within VibroDrive;
model Module "One module: a body with a prescribed internal mass and non-symmetric Coulomb friction with exact stick/slip"
  import SI = VibroDrive.Units;

  parameter SI.Mass M = 1.0 "mass of the module's body";
  parameter SI.Mass m = 0.3 "internal mass";
  parameter SI.Length b = 1.0 "amplitude of internal-mass motion";
  parameter SI.AngularVelocity omega = 11 "excitation angular frequency";
  parameter SI.Angle phi0 = 0 "initial phase of the internal mass";
  parameter SI.CoefficientOfFriction f_plus = 0.1 "forward friction coefficient";
  parameter SI.CoefficientOfFriction f_minus = 0.4 "backward friction coefficient";
  parameter SI.Acceleration g = 10 "gravitational acceleration";
  final parameter SI.Force F_plus_force = (M + m)*f_plus*g "friction force while sliding forward, F+ = (M+m)*f_plus*g";
  final parameter SI.Force F_minus_force = (M + m)*f_minus*g "magnitude of the friction force while sliding backward, F- = (M+m)*f_minus*g";

  // Set by the enclosing system (an equation there, not a connector), so that a
  // chain of modules is plain equations on arrays of components.
  SI.Force F_spring "resultant of the spring forces of the neighbouring bodies on this body";
  SI.Force F_ext "external force on the body";
  SI.AngularVelocity delta_omega "offset of the drive frequency: the drive runs at omega + delta_omega";

  SI.Length x(start = 0, fixed = true) "absolute position of the body";
  SI.Velocity v(start = 0, fixed = true) "velocity of the body";
  SI.Angle theta(start = phi0, fixed = true) "phase of the drive, xi = b*sin(theta)";
  Integer mode(start = 0) "friction mode: -1 sliding backward, 0 stuck, +1 sliding forward";
  SI.Force R "friction force on the body";
  SI.Force F "resultant of all forces on the module except friction";
  SI.Length xi "position of the internal mass relative to the body";
  SI.Velocity xi_dot "velocity of the internal mass relative to the body";
  SI.Acceleration xi_ddot "acceleration of the internal mass relative to the body";
  SI.Time time_stuck(start = 0, fixed = true) "cumulative time the module has been stuck";
  Integer switches(start = 0) "number of mode changes so far";
  SI.Power P_friction "power dissipated by friction, R*v";
  SI.Power P_actuator "power the drive delivers to the internal mass relative to the body";

protected
  // Mode-change conditions. Each is false right after the change it causes
  // (pre(mode) has moved on), so one event never re-fires itself.
  Boolean startForward = pre(mode) == 0 and F > F_plus_force "stuck module starts sliding forward";
  Boolean startBackward = pre(mode) == 0 and F < -F_minus_force "stuck module starts sliding backward";
  Boolean arrestForward = pre(mode) == 1 and v < 0 "forward-sliding module comes to rest";
  Boolean arrestBackward = pre(mode) == -1 and v > 0 "backward-sliding module comes to rest";

initial equation
  // The paper starts from rest (x = 0, v = 0): choose the mode by the rest rule.
  mode = if F > F_plus_force then 1 elseif F < -F_minus_force then -1 else 0;
  switches = 0;

equation
  // The drive phase is a state, so that a change of the drive frequency moves
  // the internal mass continuously (SPEC section 8); with delta_omega = 0,
  // theta = omega*time + phi0.
  der(theta) = omega + delta_omega;
  xi = b*sin(theta);
  xi_dot = b*(omega + delta_omega)*cos(theta);
  // delta_omega is taken as piecewise constant here (its rate is not known to
  // the model); the FMU adds m*b*der(delta_omega)*cos(theta) where a
  // co-simulation master gives the input's derivative.
  xi_ddot = -b*(omega + delta_omega)^2*sin(theta);
  // Inertia force of the internal mass, -m*xi_ddot = m*b*omega^2*sin(theta).
  F = -m*xi_ddot + F_spring + F_ext;

  der(x) = v;
  (M + m)*der(v) = F - R;
  // While stuck R = F, so der(v) = 0 and v stays exactly 0: no algebraic loop,
  // because F depends on positions and time only.
  R = if mode == 1 then F_plus_force elseif mode == -1 then -F_minus_force else F;

  der(time_stuck) = if mode == 0 then 1 else 0;
  P_friction = R*v;
  // Drive force on the internal mass is m*(der(v) + xi_ddot); its power relative to the body:
  P_actuator = m*(der(v) + xi_ddot)*xi_dot;

  // One rule covers every transition: a module at rest (just arrested, or stuck and
  // about to leave) goes where F points if F exceeds the friction limit on that side,
  // otherwise it sticks. Reversal Forward -> Backward is the case F < -F- at arrest.
  when {startForward, startBackward, arrestForward, arrestBackward} then
    mode = if F > F_plus_force then 1 elseif F < -F_minus_force then -1 else 0;
    switches = pre(switches) + (if mode <> pre(mode) then 1 else 0);
    reinit(v, 0);
  end when;

  annotation (Documentation(info = "<html>
<p>A rigid body of mass <code>M</code> carrying an internal mass <code>m</code> whose position
relative to the body is prescribed, <code>xi = b*sin(theta)</code>, with the drive phase
<code>der(theta) = omega + delta_omega</code>, <code>theta(0) = phi0</code>. With
<code>F</code> the resultant of all forces except friction (the internal mass's inertia force
plus <code>F_spring</code> and the external force <code>F_ext</code>),
<code>(M+m)*der(v) = F - R</code>.</p>
<p>Friction is non-symmetric Coulomb friction with an exact stick/slip automaton
(<code>mode</code>):</p>
<ul>
<li>Stuck (0): <code>R = F</code>, so <code>v</code> stays exactly 0. Leaves to Forward when
<code>F &gt; F+ = (M+m)*f_plus*g</code>, to Backward when <code>F &lt; -F- = -(M+m)*f_minus*g</code>.</li>
<li>Forward (+1): <code>R = F+</code>. When <code>v</code> falls to 0: Backward if <code>F &lt; -F-</code>,
otherwise Stuck; <code>v</code> is reset to exactly 0.</li>
<li>Backward (-1): <code>R = -F-</code>. When <code>v</code> rises to 0: Forward if <code>F &gt; F+</code>,
otherwise Stuck; <code>v</code> is reset to exactly 0.</li>
</ul>
<p>The initial mode follows the same rest rule from <code>F(0)</code>.
<code>switches</code> counts mode changes, <code>time_stuck</code> the time spent stuck.</p>
</html>"));
end Module;
