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
# # Exercise 1: HSV thresholds for new lighting (thesis §3.1.1, Table 3)
#
# The lab's lamps were replaced by a dim, warm light. The thesis's boxes (Table 3) no longer find
# the plate. Choose new `green` and `red` boxes (hue in degrees 0..360, a hue range with min > max
# wraps through 0; S and V 0..255) so that the detect stage's thresholding and size filter keep
# **the three green dots and the red one, and nothing else** — not the red robot part, not the belt.
#
# Useful: `checks.dim_lab_frame()` is the frame (BGR); `cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)`
# gives H in 0..179 (degrees / 2) and S, V in 0..255; look at the pixels of the dots and of the
# distractors before guessing.

# %% tags=["parameters"]
solution = False

# %%
import checks
import cv2
import matplotlib.pyplot as plt

from spotcal.session.model import Detection, HSVBox

frame = checks.dim_lab_frame()
hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
fig, axes = plt.subplots(1, 4, figsize=(14, 3))
axes[0].imshow(frame[..., ::-1]), axes[0].set_title("the frame")
for ax, channel, name in zip(axes[1:], range(3), ["H (deg/2)", "S", "V"]):
    ax.imshow(hsv[..., channel]), ax.set_title(name)
for u, v in checks.DIM_DOTS_PX:
    print(f"dot at ({u:.0f}, {v:.0f}): H, S, V =", hsv[int(v), int(u)])

# %% [markdown]
# ## Your answer
# Start from the thesis's boxes and change what the new light needs.

# %%
my_detection = Detection(
    green=HSVBox(h=(70, 112), s=(50, 210), v=(80, 220)),
    red=HSVBox(h=(350, 20), s=(110, 230), v=(90, 170)),
)

# %%
if solution:
    from solutions.hsv import DIM_LIGHT as my_detection

# %% [markdown]
# ## Check

# %%
checks.check_thresholds(my_detection)
