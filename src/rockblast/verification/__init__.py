"""rockblast.verification: analytic and published verification set-ups.

``setups`` holds the small SPH cases with closed-form answers (strip, block, plate, shock
tube, detonation tube, pressurised cavity, gas–rock column); ``rings``, ``confined`` and
``pulse_cavity`` the colliding rubber rings, the confined cylindrical charge and the
pulse-loaded cavity; ``sphere`` the pressurised spherical cavity (3D) with
Lamé's, the thick shell's and Sharpe's solutions. They are built with the same functions as blasts
(:mod:`rockblast.assembly`) and run through the one run loop.
"""
