"""The tests import the *installed* package (`pip install ./python`): the
source folder python/nspfem has no libnspfem.so, so it is taken off sys.path
(where `python -m pytest` run from python/ puts it) unless NSPFEM_LIBRARY
points at a library to use with the sources."""

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SOURCES = HERE.parent

if not os.environ.get("NSPFEM_LIBRARY"):
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != SOURCES]
sys.path.insert(0, str(HERE))  # _common.py

try:
    import nspfem  # noqa: F401
except ImportError as e:
    pytest.exit(
        f"cannot import the nspfem package ({e}); install it first: "
        f"`{sys.executable} -m pip install ./python` from the repository root",
        returncode=4,
    )
