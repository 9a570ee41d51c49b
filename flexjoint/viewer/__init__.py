"""Browser views (meshcat) of constrained motion: live, replayed, exported to HTML.

- :class:`Viewer`: the scene (URDF visuals, rotor ghost, constraint surfaces,
  end-effector paths, contact-force arrows) on a meshcat server bound to
  127.0.0.1, or offline (``server=False``) for HTML export.
- :class:`LiveView`: ``simulate(..., on_tick=LiveView(plant))`` draws a run as
  it is computed, paced to real time.
- :func:`replay`, :func:`write_replay_html`: play a saved :class:`~flexjoint.RunLog`.
  An HTML file stores each mesh once (the ghost reuses the links' meshes);
  ``detail="low"`` draws simplified meshes for a much smaller file. Surfaces
  are drawn at the run's first contact point; frames the run's robot had
  beyond its URDF (``model.addFrame``) are re-added from the log.

meshcat is imported only when a viewer is created, so ``import flexjoint``
and ``import flexjoint.viewer`` work without it.
"""

from flexjoint.viewer.errors import ViewerError
from flexjoint.viewer.live import LiveView
from flexjoint.viewer.replay import animate, replay, viewer_for_log, write_replay_html
from flexjoint.viewer.viewer import Viewer

__all__ = [
    "LiveView",
    "Viewer",
    "ViewerError",
    "animate",
    "replay",
    "viewer_for_log",
    "write_replay_html",
]
