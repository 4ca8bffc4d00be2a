within VibroDrive;
package Examples "The paper's Fig. 17 pair (k = 0.25): uncontrolled and optimal phases"
  annotation (Documentation(info = "<html>
<p>Fang &amp; Xu (2012), Fig. 17: k = f_plus/f_minus = 0.25, all modules initially at rest.
With all phases equal the three modules move identically; with phi0 = {0, 0, 3.1} the
average velocity is close to the optimum the paper reports.</p>
</html>"));
end Examples;
