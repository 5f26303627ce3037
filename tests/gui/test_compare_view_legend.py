"""The Compare view's legend never covers its curves.

Before, pyqtgraph's legend box sat in the top right corner of the deviation plot, on top of the
curves. Now the legend is a row above the plot: no part of it lies over the plot's data area, and
it names the curves drawn, in their colours.
"""

from __future__ import annotations

import pytest
from PySide6.QtCore import QRect

from support.paths import has_display

pytestmark = pytest.mark.gui

if not has_display():
    pytest.skip("no display: run under xvfb-run", allow_module_level=True)


def global_rect(widget) -> QRect:
    return QRect(widget.mapToGlobal(widget.rect().topLeft()), widget.size())


def data_area(widget) -> QRect:
    """The plot's view box (where the curves are drawn), in global pixels."""
    plot = widget.time_plot
    scene_rect = plot.plotItem.vb.sceneBoundingRect().toRect()
    return QRect(plot.viewport().mapToGlobal(plot.mapFromScene(scene_rect.topLeft())), scene_rect.size())


def test_the_legend_is_beside_the_curves_not_over_them(qtbot):
    from mocap_studio.gui.compare_view import CompareView
    from mocap_studio.recognition.compare_scene import CompareScene
    from support.recognition_sets import kick

    view = CompareView()
    qtbot.addWidget(view)
    view.resize(1000, 700)
    view.show()
    qtbot.waitExposed(view)
    master = kick(100)
    bent = master.motion.copy()
    bent[20:70, master.skeleton.channel_index("LeftLeg.Rx")] -= 35.0  # the student bends the other knee
    view.model.show(
        CompareScene.build(master, master.with_motion(bent)), template_name="master", recording_name="student"
    )
    qtbot.wait(50)
    assert view.time_plot.plotItem.legend is None  # no legend box inside the plot
    inside = [item for item in view.time_plot.plotItem.vb.scene().items() if type(item).__name__ == "LegendItem"]
    assert inside == []
    area = data_area(view)
    assert not global_rect(view.legend).intersects(area)
    ranked = [name for name, _ in view.scene.comparison.ranking()[:3]]
    assert view.legend.names() == ["mean of joint angles"] + ranked  # the top joints, named as the curves they are
    view.ranking_table.selectRow(1)
    assert view.legend.names()[-1] == f"{ranked[1]} (selected)"
