"""numpy/scipy molecular dynamics of frictionless Hertzian disks in a circular container (paper App. D).

Force law :mod:`.hertz`, wall :mod:`.wall`, system and total force :mod:`.forces`, :mod:`.hessian`,
:mod:`.observables`, :mod:`.neighbors`; relaxers :mod:`.damped`, :mod:`.fire`, :mod:`.newton` with
:mod:`.result` and the dispatcher :mod:`.relax`; :mod:`.packing`, :mod:`.growth`; the run:
:mod:`.parameters`, :mod:`.initial`, :mod:`.checkpoint`, :mod:`.output`, :mod:`.protocol`.
Submodules are imported explicitly.
"""
