"""Runs pytest on tests/blender inside the Blender binary:

    blender -b --factory-startup --python-exit-code 1 \
        --python tests/blender/run_in_blender.py -- [pytest args]

Debian's Blender uses the system Python 3.11 (pytest from python3-pytest).
"""

import os
import sys

import pytest

here = os.path.dirname(os.path.abspath(__file__))
args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
code = pytest.main(["-p", "no:cacheprovider", "--rootdir", here, here] + args)
sys.exit(int(code))
