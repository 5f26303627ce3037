"""Text in the 3D scenes: captions pinned to a world point, and lines pinned to a window corner.

Both are plain 2D text actors placed in display pixels from a reference coordinate: never hidden
by geometry, readable at any pane size (a VTK legend box scales its text with the viewport and
turns tiny in a strip), and far cheaper per frame than point-label placement, which re-sorts
its labels on every render.
"""

from __future__ import annotations

from vtkmodules.vtkRenderingCore import vtkCoordinate, vtkTextActor

from .palette import TEXT_BACKGROUND, rgb

LABEL_GAP_PIXELS = 4.0
LEGEND_FONT_SIZE = 15
LEGEND_LINE_PIXELS = 22
TEXT_BACKGROUND_OPACITY = 0.75  # a label stays readable over a skeleton behind it


def _text_actor(text: str, size: int, color, bold: bool = False) -> vtkTextActor:
    actor = vtkTextActor()
    actor.SetInput(text)
    actor.SetTextScaleModeToNone()
    prop = actor.GetTextProperty()
    prop.SetFontSize(size)
    prop.SetBold(bold)
    prop.SetColor(*color)
    prop.SetVerticalJustificationToBottom()
    prop.SetBackgroundColor(*rgb(TEXT_BACKGROUND))
    prop.SetBackgroundOpacity(TEXT_BACKGROUND_OPACITY)
    prop.SetFrame(False)
    return actor


def world_label(plotter, position, text: str, *, size: int, bold: bool, color) -> vtkTextActor:
    """A caption whose place is a world point plus a few pixels (the nudge apart of overlaid labels)."""
    actor = _text_actor(text, size, color, bold)
    anchor = vtkCoordinate()
    anchor.SetCoordinateSystemToWorld()
    anchor.SetValue(*(float(v) for v in position))
    coordinate = actor.GetPositionCoordinate()
    coordinate.SetCoordinateSystemToDisplay()
    coordinate.SetReferenceCoordinate(anchor)
    coordinate.SetValue(0.0, 0.0)
    # no name: a pyvista name is unique per plotter, and the next group's actors are built
    # while this group's are still on screen
    plotter.add_actor(actor, reset_camera=False, pickable=False, render=False)
    return actor


def move_label(actor: vtkTextActor, position) -> None:
    actor.GetPositionCoordinate().GetReferenceCoordinate().SetValue(*(float(v) for v in position))


def align_label(actor: vtkTextActor, text: str, align: str) -> None:
    """Centred, or ending / starting a few pixels from the label point (two labels side by side)."""
    prop = actor.GetTextProperty()
    nudge = {"right": -LABEL_GAP_PIXELS, "left": LABEL_GAP_PIXELS}.get(align, 0.0)
    {"right": prop.SetJustificationToRight, "left": prop.SetJustificationToLeft}.get(
        align, prop.SetJustificationToCentered
    )()
    actor.GetPositionCoordinate().SetValue(nudge, 0.0)
    actor.SetInput(text)


def restack_corner_lines(actors: list[vtkTextActor], shown: list[bool]) -> None:
    """Show the lines ``shown`` says, one under the other without gaps."""
    row = 0
    for actor, visible in zip(actors, shown):
        actor.SetVisibility(bool(visible))
        if visible:
            actor.GetPositionCoordinate().SetValue(-12.0, -12.0 - LEGEND_LINE_PIXELS * (row + 1))
            row += 1


def corner_lines(plotter, entries: list[tuple[str, tuple[float, float, float]]]) -> list[vtkTextActor]:
    """Coloured lines of text at the top right corner, one under the other (the legend: the
    colour is the key, the bundled font has no bullet glyph)."""
    actors = []
    for i, (text, color) in enumerate(entries):
        corner = vtkCoordinate()
        corner.SetCoordinateSystemToNormalizedViewport()
        corner.SetValue(1.0, 1.0)
        actor = _text_actor(text, LEGEND_FONT_SIZE, color)
        position = actor.GetPositionCoordinate()
        position.SetCoordinateSystemToDisplay()
        position.SetReferenceCoordinate(corner)
        position.SetValue(-12.0, -12.0 - LEGEND_LINE_PIXELS * (i + 1))
        actor.GetTextProperty().SetJustificationToRight()
        plotter.add_actor(actor, reset_camera=False, pickable=False, render=False)
        actors.append(actor)
    return actors
