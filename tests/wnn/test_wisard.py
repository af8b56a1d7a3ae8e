"""Supervised WiSARD: learns, generalises, bleaching breaks ties, errors are clear."""

import numpy as np
import pytest
from sklearn.datasets import load_digits

from wisardq.wnn import WiSARD


def test_training_patterns_are_recalled():
    x = np.random.default_rng(0).integers(0, 2, (200, 30))
    y = np.arange(200) % 4
    w = WiSARD(30, 3, seed=1).fit(x, y)
    r = w.response(x)
    assert r.shape == (200, 4)
    assert np.all(r[np.arange(200), y] == 10)  # every RAM of the true class fires


def test_digits_accuracy_with_bleaching():
    data, labels = load_digits(return_X_y=True)
    bits = (data > 7).astype(np.uint8)
    order = np.random.default_rng(0).permutation(len(labels))
    train, test = order[:1257], order[1257:]
    w = WiSARD(64, 8, bleaching=True, seed=3).fit(bits[train], labels[train])
    acc = (w.predict(bits[test]) == labels[test]).mean()
    plain = WiSARD(64, 8, bleaching=False, seed=3).fit(bits[train], labels[train])
    acc_plain = (plain.predict(bits[test]) == labels[test]).mean()
    assert acc > 0.85
    assert acc >= acc_plain  # bleaching resolves the ties that saturated RAMs cause


def test_labels_of_any_type_and_incremental_fit():
    x = np.array([[1, 1, 0, 0], [0, 0, 1, 1]])
    w = WiSARD(4, 2, seed=0).fit(x[:1], ["left"])
    w.fit(x[1:], ["right"])
    assert w.predict(x).tolist() == ["left", "right"]


def test_unfitted_and_bad_shapes_are_clear_errors():
    w = WiSARD(8, 2)
    with pytest.raises(RuntimeError, match="not fitted"):
        w.predict(np.zeros((1, 8)))
    with pytest.raises(ValueError, match="8 columns"):
        w.fit(np.zeros((2, 7)), [0, 1])
    with pytest.raises(ValueError, match="y must have shape"):
        w.fit(np.zeros((2, 8)), [0])
