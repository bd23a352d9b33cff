"""Molecular dynamics of frictionless Hertzian disks in a circular container (paper App. D), numpy/scipy.

Kernel, wall, forces, Hessian, observables; relaxers; packing, growth; the run (parameters ... protocol).
"""
