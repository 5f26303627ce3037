# PyInstaller runtime hook: runs inside the built application before its entry script, so numba's
# cache folder is set before anything imports numba (see mocap_studio/frozen.py for why).
from mocap_studio.frozen import configure_frozen_environment

configure_frozen_environment()
