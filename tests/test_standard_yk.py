"""The standard dual-YK scheme: the model order grows, reduction brings it back."""
import numpy as np

from pyid.standard_yk import identify_standard

from test_yk import CTRL, NOMINAL, TRUE, identify, record, rel_error


def test_standard_scheme_order_grows_and_reduces_to_truth():
    rec = record(1.0)
    st = identify_standard(rec.u, rec.y, 1.0, CTRL, NOMINAL, order=4)
    assert st.full_order == 7 > 1                 # deg a_N + deg m2 + deg R
    # the rebuilt full-order model is the true plant, checked on its frequency response
    for w in (1e-4, 1e-3, 3e-3, 1e-2, 3e-2):
        s = 1j * w
        g = np.polyval(st.full.b, s) / np.polyval(st.full.a, s)
        g0 = np.polyval(TRUE.b, s) / np.polyval(TRUE.a, s)
        assert abs(g - g0) <= 1e-4 * abs(g0)
    assert rel_error(st.reduced) < 1e-4


def test_both_schemes_on_the_same_noisy_record():
    errs_std, errs_mod = [], []
    for seed in range(8):
        rec = record(1.0, noise_sigma=0.1, seed=seed)
        errs_std.append(rel_error(identify_standard(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL, 4).reduced))
        errs_mod.append(rel_error(identify(rec.u, rec.y_meas, 1.0, CTRL, NOMINAL).model))
    # both are informative; the fixed-order scheme is not worse on average
    assert max(errs_std) < 0.05 and max(errs_mod) < 0.05
    assert np.mean(errs_mod) <= np.mean(errs_std)
