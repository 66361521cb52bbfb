"""Runs pytest on tests/blender inside the Blender binary:

    blender -b --factory-startup --python-exit-code 1 \
        --python tests/blender/run_in_blender.py -- [pytest args]

Debian's Blender uses the system Python 3.11 (pytest from python3-pytest).
"""

import os
import sys

import bpy
import pytest

here = os.path.dirname(os.path.abspath(__file__))
args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
code = pytest.main(["-p", "no:cacheprovider", "--rootdir", here, here] + args)
sys.stdout.flush()
sys.stderr.flush()
if bpy.app.background:
    sys.exit(int(code))
# In a window, Blender 3.4.1 segfaults in its own exit path (while writing
# quit.blend) after an undo test followed by a test that blocks the event
# loop on a child Blender -- also with the add-on disabled and no threads
# left. The tests are over: leave without that path.
os._exit(int(code))
