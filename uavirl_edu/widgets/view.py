"""The base of every control panel: its notebook output is the live widget plus a picture.

A panel's ``_repr_mimebundle_`` holds the ipywidgets view (JupyterLab and Voila draw the live
controls) and an ``image/png`` of the figure it shows now, so a static viewer (GitHub,
nbviewer, a notebook opened without its kernel) shows that picture instead of ``VBox(...)``.
"""

from __future__ import annotations

import base64
from collections.abc import Iterator
from typing import Any

import ipywidgets as W

from .playback import figure_png

__all__ = ["WidgetView", "RedrawnView", "snapshot_png"]


def _images(widget: W.Widget) -> Iterator[W.Image]:
    if isinstance(widget, W.Image):
        yield widget
    for child in getattr(widget, "children", ()):
        yield from _images(child)


def snapshot_png(widget: W.Widget) -> bytes | None:
    """The largest PNG among the images inside ``widget`` (its figure), or None."""
    pngs = [bytes(image.value) for image in _images(widget)
            if image.format == "png" and image.value]
    return max(pngs, key=len) if pngs else None


class WidgetView:
    """Mixin for a panel that keeps its ipywidgets tree in ``self.widget``:
    ``display(panel)`` shows the live widget, or its picture where widgets cannot run."""

    widget: W.Widget

    def _repr_mimebundle_(self, **kwargs: Any) -> dict[str, Any]:
        bundle = dict(self.widget._repr_mimebundle_(**kwargs))
        png = snapshot_png(self.widget)
        if png is not None:
            bundle["image/png"] = base64.b64encode(png).decode("ascii")
        return bundle


class RedrawnView(WidgetView):
    """A panel over a controller with ``draw(figure)`` and ``table_html()``: each widget
    change calls a setter of the controller (:meth:`_then_redraw`), then the figure
    (``self.image``) and the table (``self.table``) are drawn again; a setter's ValueError
    shows in ``self.message`` instead, and the last good state stays."""

    controls: Any
    figure: Any
    image: W.Image
    table: W.HTML
    message: W.HTML

    def _then_redraw(self, setter: Any, change: dict) -> None:
        try:
            setter(change["new"])
        except ValueError as error:
            self.message.value = f"<b>{error}</b>"
            return
        self.message.value = ""
        self.redraw()

    def redraw(self) -> None:
        self.controls.draw(self.figure)
        self.image.value = figure_png(self.figure)
        self.table.value = self.controls.table_html()
