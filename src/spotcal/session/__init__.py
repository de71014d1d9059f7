"""A session on disk (docs/session-format.md): ``model`` what a loaded session is, ``load`` its one
loader and discovery, ``frames`` the rows of poses.csv and their images, ``write`` the writer,
``legacy`` FraDIA's spots.cfg, ``truth`` a simulated session's ground truth; ``importer`` new sessions
from a controller's pose file (``controller``) or a ROS 2 bag (``bag``, with `spotcal.core.tftree`)."""
