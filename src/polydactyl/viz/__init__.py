"""Figures: matplotlib plots that take ``ax=None`` and return their artists (never ``plt.show()``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "animate_gait": ".gait",
    "plot_passive_sets": ".passive",
    "plot_load_response": ".physics",
    "plot_verification": ".physics",
    "plot_grasp_2d": ".plot2d",
    "plot_grasp_3d": ".plot3d",
    "plot_grip": ".plot3d",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

if TYPE_CHECKING:
    from .gait import animate_gait
    from .passive import plot_passive_sets
    from .physics import plot_load_response, plot_verification
    from .plot2d import plot_grasp_2d
    from .plot3d import plot_grasp_3d, plot_grip

__all__ = [
    "animate_gait",
    "plot_grasp_2d",
    "plot_grasp_3d",
    "plot_grip",
    "plot_load_response",
    "plot_passive_sets",
    "plot_verification",
]
