"""Particle displacement data and the profiles made from it.

- :mod:`.readers`: every file format in, one :class:`~.displacement.DisplacementData` out
  (:func:`~.readers.read_displacements`).
- :mod:`.displacement`: the matched positions before and after growth, and what did not make it in.
- :mod:`.profiles`: angle-averaged radial and tangential displacement profiles with sector-bootstrap errors.
- :mod:`.synthetic`: seeded particle data from the theory, for tests, benchmarks and teaching.
"""
