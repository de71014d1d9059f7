"""The bad-pose test's limit, computed without importing scipy.stats, is scipy.stats' own number."""

import pytest
from scipy.stats import chi2

from spotcal.calibrate import robust


@pytest.mark.parametrize("n_poses", [1, 6, 17, 40, 1000])
def test_the_limit_is_the_chi_square_quantile_over_its_median(n_poses):
    expected = chi2.isf(robust.FALSE_REJECTION / n_poses, df=robust.DOF) / chi2.median(df=robust.DOF)
    assert robust.rejection_limit(n_poses) == float(expected)
