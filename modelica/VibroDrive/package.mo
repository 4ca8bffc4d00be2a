within;
package VibroDrive "Three-module vibration-driven system with non-symmetric Coulomb friction (Fang & Xu 2012)"
  annotation (
    version = "0.1.0",
    Documentation(info = "<html>
<p>A chain of N identical modules moving along a line on a rough horizontal plane
(H.-B. Fang and J. Xu, <i>Dynamics of a three-module vibration-driven system with
non-symmetric Coulomb's dry friction</i>, Multibody System Dynamics 27 (2012) 455&ndash;485).
Each module is a rigid body of mass M carrying an internal mass m whose position relative
to the body is prescribed, &xi; = b sin(&omega; t + &phi;<sub>0</sub>). Neighbouring bodies are
joined by linear springs of stiffness c. Friction is non-symmetric Coulomb friction with
exact stick/slip modes (a stuck module has velocity exactly zero).</p>
<p>The package has no dependency on the Modelica Standard Library: the SI types it needs
are declared in <code>VibroDrive.Units</code>.</p>
<ul>
<li><code>Module</code>: one body with its internal mass and stick/slip automaton.</li>
<li><code>ThreeModuleSystem</code>: the chain of N (default 3) modules with the paper's parameters.</li>
<li><code>Examples</code>: the paper's Fig. 17 pair (k = 0.25).</li>
</ul>
</html>"));
end VibroDrive;
