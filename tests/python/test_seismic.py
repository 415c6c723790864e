"""The b-value estimator on synthetic Gutenberg-Richter catalogs of known b."""
import numpy as np
import pytest

import mesolith as ml


@pytest.mark.parametrize("b_true", [0.8, 1.0, 1.5])
def test_aki_utsu_recovers_known_b(b_true):
    """3000 continuous magnitudes above mc = 0, 10 seeds: the estimate lies within two of its
    (Shi-Bolt) standard errors of the truth in at least 8 of 10 seeds (a 95 % interval gives 9.5
    of 10 on average), and the mean over seeds is within 3 % of the truth (the MLE's bias is
    b/n, 0.03 %; its scatter over 10 seeds about 0.6 %)."""
    est = [ml.seismic.b_value(ml.seismic.synthetic_catalog(3000, b_true, seed=s), mc=0.0) for s in range(10)]
    inside = sum(abs(e.b - b_true) < 2 * e.sigma for e in est)
    assert inside >= 8
    assert abs(np.mean([e.b for e in est]) / b_true - 1.0) < 0.03
    for e in est:
        assert e.n == 3000 and e.mc == 0.0
        # Shi-Bolt sigma ~ b / sqrt(n) for an exponential sample.
        assert e.sigma == pytest.approx(b_true / np.sqrt(3000), rel=0.1)


def test_least_squares_fit_agrees_roughly():
    m = ml.seismic.synthetic_catalog(5000, 1.0, seed=4)
    lsq = ml.seismic.b_value_lsq(m, mc=0.0)
    assert lsq.b == pytest.approx(1.0, rel=0.1)  # biased and noisier than the MLE, but close


def test_bad_catalogs():
    with pytest.raises(ml.ParameterError, match="at least 2"):
        ml.seismic.b_value([1.0])
    with pytest.raises(ml.ParameterError, match="finite"):
        ml.seismic.b_value([1.0, float("nan"), 2.0])
    with pytest.raises(ml.ParameterError, match="method"):
        ml.seismic.b_value([1.0, 2.0, 3.0], method="eyeball")
