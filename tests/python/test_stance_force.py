"""The stance-force feed-forward never jumps: less planned support than one foot carries less."""
import numpy as np

from quadctl import _core as c


def test_a_foot_ramping_in_alone_takes_only_its_weight_share():
    m, g = 12.0, np.array([0.0, 0.0, -9.81])
    for w in (0.0, 0.01, 0.1, 0.5, 0.99, 1.0):
        f = np.array(c.stance_foot_forces([w, 0, 0, 0], [1, 1, 1, 1], m, g))
        np.testing.assert_allclose(f[0], w * m * g, rtol=1e-12)
        np.testing.assert_array_equal(f[1:], 0)
    # a trot with beta_t < 0.5: the two pairs' ramps overlap to less than one foot in total
    f = np.array(c.stance_foot_forces([0.3, 0.2, 0.2, 0.3], [1, 1, 1, 1], m, g))
    np.testing.assert_allclose(f.sum(axis=0), 1.0 * m * g, rtol=1e-12)  # sum w = 1: exactly the weight
    f = np.array(c.stance_foot_forces([0.2, 0.1, 0.1, 0.2], [1, 1, 1, 1], m, g))
    np.testing.assert_allclose(f.sum(axis=0), 0.6 * m * g, rtol=1e-12)
    # continuity: a small change of the weights changes the forces by a small amount
    w0 = np.array([0.45, 0.0, 0.0, 0.45])
    f0 = np.array(c.stance_foot_forces(list(w0), [1] * 4, m, g))
    f1 = np.array(c.stance_foot_forces(list(w0 + [0.01, 0, 0, 0.01]), [1] * 4, m, g))
    assert np.abs(f1 - f0).max() < 0.02 * m * 9.81
