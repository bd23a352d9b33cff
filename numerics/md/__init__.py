"""numpy/scipy molecular dynamics of frictionless Hertzian disks (paper App. D).

Modules: :mod:`.forces` (force law, energy, Hessian, pressure), :mod:`.neighbors`
(Verlet list), :mod:`.damped`, :mod:`.fire`, :mod:`.newton` (relaxers) with
:mod:`.relax` (common result and dispatcher), :mod:`.packing` (placement,
compression), :mod:`.growth` (differential growth), :mod:`.protocol` (the whole
run, checkpoints, NPZ output).  Submodules are imported explicitly.
"""
