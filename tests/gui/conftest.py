"""The GUI tests' shared fixtures: a window with private settings, small datasets, a 3D viewer."""

from support.gui_support import dataset, private_window_config  # noqa: F401 -- fixtures
from support.viewer_support import other_result, result, viewer  # noqa: F401 -- fixtures
