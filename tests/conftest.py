"""Test configuration: hypothesis runs derandomized, so that every run (and CI) explores the same examples.

A property failure is then reproducible by rerunning the test; to explore new examples locally, run
``pytest --hypothesis-profile=explore``.
"""

from hypothesis import settings

settings.register_profile("default", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile("default")
