"""Runs the pytest suite of the Python package (tests/python/CMakeLists.txt registers it
with ctest): exit 77, reported as skipped, where pytest or numpy is missing."""

import os
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print(f"SKIPPED: the Python tests need pytest and numpy ({e}); Debian: python3-pytest "
          "python3-numpy")
    sys.exit(77)

here = os.path.dirname(os.path.abspath(__file__))
sys.exit(pytest.main([here, "-q", "-rs", "-p", "no:cacheprovider", *sys.argv[1:]]))
