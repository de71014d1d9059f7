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
# # Exercise 3: one position per pose from n frames (thesis eq. 33–34)
#
# One pixel of jitter moves a dot's z by 2–3 cm (§3.2), so the thesis takes n frames per pose and
# combines the dot positions found in each, trusting a frame less the larger its minimisation cost
# g(i): q(i) = 1/g(i), Q = Σ q(i), X = (1/Q) Σ q(i) x(i) (likewise Y, Z); the pose's error is the
# largest g(i).
#
# Write `average(xyz_m, g)`: `xyz_m` is n × 3 (metres, camera frame), `g` has n costs; return
# `(xyz, error)`.

# %% tags=["parameters"]
solution = False

# %%
import checks
import numpy as np

# %% [markdown]
# ## Your answer


# %%
def average(xyz_m, g):
    return np.mean(xyz_m, axis=0), np.mean(g)  # replace: every frame trusted alike


# %%
if solution:
    from solutions.weighted import weighted_position as average

# %% [markdown]
# ## Check

# %%
checks.check_weighted_average(average)
