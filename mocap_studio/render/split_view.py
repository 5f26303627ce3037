"""Two viewports with one camera: the first template on the left, the second on the right.

Both halves show the same sources and floor, and the meshes are shared, so a frame still costs
one update per skeleton; the legend moves to the right half to keep to the window's corner.
"""

from __future__ import annotations

from vtkmodules.vtkRenderingCore import vtkRenderer


def _second_renderer(first) -> vtkRenderer:
    second = vtkRenderer()
    second.SetViewport(0.5, 0.0, 1.0, 1.0)
    second.SetGradientBackground(first.GetGradientBackground())
    second.SetBackground(*first.GetBackground())
    second.SetBackground2(*first.GetBackground2())
    second.SetUseOIT(False)
    second.SetActiveCamera(first.GetActiveCamera())
    second.AutomaticLightCreationOff()
    lights = first.GetLights()
    lights.InitTraversal()
    for _ in range(lights.GetNumberOfItems()):
        second.AddLight(lights.GetNextItem())  # the same light kit, so the two templates shade alike
    return second


def open_split(plotter, *, shared: list, moved: list, right_only: list) -> vtkRenderer:
    """Add the right-hand viewport: ``shared`` actors are drawn in both halves, ``moved`` ones
    (the legend) and ``right_only`` ones (the second template) only in the right half."""
    first = plotter.renderer
    second = _second_renderer(first)
    first.SetViewport(0.0, 0.0, 0.5, 1.0)
    for actor in shared:
        second.AddViewProp(actor)
    for actor in moved + right_only:
        first.RemoveViewProp(actor)
        second.AddViewProp(actor)
    plotter.ren_win.AddRenderer(second)
    return second


def close_split(plotter, second: vtkRenderer, *, back: list) -> None:
    """Remove the right-hand viewport; ``back`` actors return to the single view."""
    first = plotter.renderer
    plotter.ren_win.RemoveRenderer(second)
    second.RemoveAllViewProps()
    first.SetViewport(0.0, 0.0, 1.0, 1.0)
    for actor in back:
        first.AddViewProp(actor)
