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
# # Exercise 2: numbering the dots (thesis eq. 5–7)
#
# The recogniser has found the red dot and three green ones. Number the greens as the plate frame
# does (Fig. 7): dot 1 is red, and dots 2, 3, 4 follow **counter-clockwise as seen from the camera**.
# The thesis takes each dot's offset (u_i, v_i) from the centre, its angle θ̂_i = atan2(v_i, u_i)
# (eq. 6), the angle relative to the red dot θ_i = θ̂_i − θ̂_1 (eq. 7), and sorts. Mind that the
# image's v axis points *down*.
#
# Write `number(red_px, greens_px)`: `red_px` is (u, v), `greens_px` a 3 × 2 array; return the
# indices into `greens_px` of dots 2, 3 and 4, in that order.

# %% tags=["parameters"]
solution = False

# %%
import checks
import numpy as np

# %% [markdown]
# ## Your answer


# %%
def number(red_px, greens_px):
    return np.arange(3)  # replace: this keeps the order the recogniser happened to find


# %%
if solution:
    from solutions.numbering import number_dots as number

# %% [markdown]
# ## Check (200 random views of the plate through the lab camera)

# %%
checks.check_numbering(number)
