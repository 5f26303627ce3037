"""Recognition and coaching: kick features, the DTW template classifier, master–student comparison.

Qt-free: the GUI views in ``mocap_studio.gui`` only show what these modules compute.
"""
