"""The bad-pose test's limit, computed without importing scipy.stats, is scipy.stats' own number."""

import numpy as np
import pytest
from scipy.stats import chi2

from spotcal.calibrate import robust


@pytest.mark.parametrize("n_poses", [1, 6, 17, 40, 1000])
def test_the_limit_is_the_chi_square_quantile_over_its_median(n_poses):
    dof = np.array([8, 6, 48, 816])  # four dots, one dot missing, a ChArUco view, kuka2's chessboard
    expected = chi2.isf(robust.FALSE_REJECTION / n_poses, df=dof) / chi2.median(df=dof)
    np.testing.assert_allclose(robust.rejection_limit(n_poses, dof), expected, rtol=1e-14)
    np.testing.assert_allclose(robust.chi2_median(dof), chi2.median(df=dof), rtol=1e-14)
