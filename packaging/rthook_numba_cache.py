# PyInstaller runtime hook: runs inside the built application before its entry script, so numba's
# cache folder is set before anything imports numba (see mocap_studio/frozen.py for why).
import sys

from mocap_studio.frozen import configure_frozen_environment

try:
    configure_frozen_environment()
except OSError as error:  # no writable cache folder anywhere: numba then tries its own locations
    print(f"mocap-studio: warning: no folder for numba's compiled kernels ({error})", file=sys.stderr)
