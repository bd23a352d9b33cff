"""The fit of the odd-screening theory to angle-averaged displacement profiles.

From the bottom up:

- :mod:`.problem`: the forward model (a :class:`~.problem.Sample` per binned profile, the weighted residuals).
- :mod:`.branches`: the resonances ``J1(omega r_out) = 0`` that split the likelihood into branches.
- :mod:`.search`: the global search, branch by branch; :mod:`.oracle`: a brute-force grid to check it.
- :mod:`.results`: what a fit returns; :mod:`.models`: the three nested models ``elastic`` ⊂ ``even`` ⊂ ``odd``.
- :mod:`.spectral`, :mod:`.fields`, :mod:`.inclusion`: the fit of every registered growth field.
- :mod:`.chirality`: the calibrated odd-against-even test; :mod:`.handedness`: the model-free tangential
  amplitude and its ensemble test.
- :mod:`.fit_profiles`: the public entry on binned samples (:func:`~.fit_profiles.fit_samples`, the verdict);
  :mod:`.datasets`: from particle data to a fit (scene, radial range, profile, errors, fits).
"""
