"""Tuple mapping: a seeded permutation, padded when n does not divide L."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wisardq.rng import SplitMix64
from wisardq.wnn.mapping import addresses, make_mapping


@given(st.integers(1, 120), st.integers(1, 16), st.integers(0, 2**64 - 1))
def test_mapping_is_a_permutation_plus_padding(bits, n, seed):
    m = make_mapping(bits, n, SplitMix64(seed))
    rams = -(-bits // n)
    assert m.shape == (rams, n)
    flat = m.ravel()
    assert sorted(flat[:bits].tolist()) == list(range(bits))
    assert flat.min() >= 0 and flat.max() < bits


def test_same_seed_same_mapping_other_seed_other_mapping():
    a = make_mapping(30, 3, SplitMix64(5))
    assert np.array_equal(a, make_mapping(30, 3, SplitMix64(5)))
    assert not np.array_equal(a, make_mapping(30, 3, SplitMix64(6)))


def test_address_reads_first_tuple_bit_as_least_significant():
    mapping = np.array([[2, 0, 1]], dtype=np.int64)
    out = np.empty(1, dtype=np.int64)
    addresses(mapping, np.array([0, 1, 1], dtype=np.uint8), out)
    # bits[2]=1 -> 2**0, bits[0]=0 -> 0, bits[1]=1 -> 2**2
    assert out[0] == 0b101


@pytest.mark.parametrize("n", [0, 17, -1])
def test_tuple_size_out_of_range_is_refused(n):
    with pytest.raises(ValueError, match="tuple_size"):
        make_mapping(30, n, SplitMix64(0))
