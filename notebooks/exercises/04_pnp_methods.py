# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Exercise 4: the plate's pose by PnP, and which PnP (thesis §4.1)
#
# The thesis rejected its method 1 because the plate's pose from one frame
# (`FindExtrinsicCameraParams2`, today `cv2.solvePnP`) was too inaccurate with so small a plate.
#
# 1. Write `solve(dots_px, camera, plate)` returning the plate's pose in the camera frame as a
#    `spotcal.transforms.Transform` named `plate_in_camera` (child `"plate"`, parent `"camera"`).
#    `dots_px` are dots 1..4 in distorted pixels; `camera.matrix`, `camera.dist_coeffs` and
#    `plate.dots_in_plate_m` hold what OpenCV needs. The check wants 0.1 mm and 0.01° on exact data.
# 2. Then compare the solvers on noisy dots in the table below, and explain what you see.

# %% tags=["parameters"]
solution = False

# %%
import checks
import cv2

from spotcal.core.transforms import Transform

# %% [markdown]
# ## Your answer


# %%
def solve(dots_px, camera, plate):
    return Transform.identity("plate", "camera")  # replace with cv2.solvePnP


# %%
if solution:
    from solutions.pnp import plate_in_camera as solve

# %% [markdown]
# ## Check

# %%
checks.check_plate_pose(solve)

# %% [markdown]
# ## Which solver? 200 views, 0.3 px of noise on each dot
# Errors of `plate_in_camera` against truth. Why is depth (and so translation) so much worse than
# the pixel noise suggests, and what does that say about the thesis's method 1?

# %%
checks.pnp_error_table(
    {
        "ITERATIVE": cv2.SOLVEPNP_ITERATIVE,
        "IPPE": cv2.SOLVEPNP_IPPE,
        "SQPNP": cv2.SOLVEPNP_SQPNP,
        "EPNP": cv2.SOLVEPNP_EPNP,
    }
)
