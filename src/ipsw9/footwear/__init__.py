"""Chapter 2: force control for the Automated Footwear Testing System (AFTS).

* :mod:`~ipsw9.footwear.elastic_block` -- section 2.4: Navier equations (2.2)-(2.4) on the unit
  block, the force-response matrix A of (2.5)-(2.7), its verification and conditioning.
* :mod:`~ipsw9.footwear.stewart` -- section 2.3: 6-6 Stewart platform kinematics, waypoint
  motion linear in leg space, platform origins (Figures 2.2, 2.3).
* :mod:`~ipsw9.footwear.path` -- the synthetic heel-toe path and its 34-point cubic-spline
  parametrisation (section 2.5, Figures 2.6, 2.7).
* :mod:`~ipsw9.footwear.force_control` -- sections 2.2 and 2.5: sole contact with Coulomb
  stick/slip, Jacobian (2.1), closed-loop control and gradient-free path optimisation.
* :mod:`~ipsw9.footwear.verdict` -- what of the chapter reproduced.
* :mod:`~ipsw9.footwear.claims` -- the chapter's claims ledger.
* :mod:`~ipsw9.footwear.figures` -- the figures, drawn from the compute steps' outputs.
"""
