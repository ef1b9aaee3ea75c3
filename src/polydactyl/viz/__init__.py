"""Figures and interactive pages.

matplotlib figures take ``ax=None`` and return their artists or figure (never ``plt.show()``);
:func:`view` writes a self-contained interactive HTML page of any result (the ``viz`` extra, plotly).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import attach

_WHERE = {
    "animate_gait": ".gait",
    "plot_gait": ".gait",
    "plot_passive_sets": ".passive",
    "plot_gripper_poses": ".grippers",
    "plot_load_response": ".physics",
    "plot_verification": ".physics",
    "plot_grasp_2d": ".plot2d",
    "plot_contact_groups_3d": ".plot3d",
    "plot_grasp_3d": ".plot3d",
    "plot_grip": ".plot3d",
    "animate_groping": ".results",
    "plot_concurrent": ".results",
    "plot_pairs": ".results",
    "plot_plan": ".results",
    "plot_regions": ".results",
    "plot_triangle": ".results",
    "view": ".web",
    "write_html": ".web",
}
__getattr__, __dir__ = attach(__name__, _WHERE)

if TYPE_CHECKING:
    from .gait import animate_gait, plot_gait
    from .grippers import plot_gripper_poses
    from .passive import plot_passive_sets
    from .physics import plot_load_response, plot_verification
    from .plot2d import plot_grasp_2d
    from .plot3d import plot_contact_groups_3d, plot_grasp_3d, plot_grip
    from .results import (
        animate_groping,
        plot_concurrent,
        plot_pairs,
        plot_plan,
        plot_regions,
        plot_triangle,
    )
    from .web import view, write_html

__all__ = [
    "animate_gait",
    "animate_groping",
    "plot_concurrent",
    "plot_contact_groups_3d",
    "plot_gait",
    "plot_grasp_2d",
    "plot_grasp_3d",
    "plot_grip",
    "plot_gripper_poses",
    "plot_load_response",
    "plot_pairs",
    "plot_passive_sets",
    "plot_plan",
    "plot_regions",
    "plot_triangle",
    "plot_verification",
    "view",
    "write_html",
]
