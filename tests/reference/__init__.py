"""Slow, obvious reference implementations the tests pin the library's fast paths to.

They take the production object as input and recompute its result from first
principles (numpy, SciPy), so a fast path that goes wrong disagrees with them:

- :func:`reference.plant.derivative_reference`, :func:`reference.plant.link_dynamics_reference`:
  the plant's KKT system solved term by term (for :meth:`flexjoint.Plant.derivative`);
- :func:`reference.trajectories.polynomial_reference`,
  :func:`reference.trajectories.spline_reference`: trajectory values and derivatives
  (for :meth:`flexjoint.controllers.trajectories.Polynomial.evaluate` and ``Spline.evaluate``).

Import them as ``from reference.plant import derivative_reference`` (pytest puts
``tests/`` on ``sys.path``; scripts outside the tests add it themselves).
"""
