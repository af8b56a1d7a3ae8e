"""The portable generator: reference values, recipes and their invariants."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from wisardq.rng import SplitMix64, derive_seed, state_from_hex, state_to_hex

MASK = (1 << 64) - 1


def splitmix_reference(seed: int, n: int) -> list[int]:
    """SplitMix64 written with Python ints, independent of the numba kernels."""
    out, x = [], seed
    for _ in range(n):
        x = (x + 0x9E3779B97F4A7C15) & MASK
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        out.append(z ^ (z >> 31))
    return out


def test_known_first_output_for_seed_zero():
    # The published first output of SplitMix64 seeded with 0 (Vigna's reference splitmix64.c).
    assert SplitMix64(0).next_u64() == 0xE220A8397B1DCDAF


@given(st.integers(0, MASK))
def test_matches_pure_python_reference(seed):
    g = SplitMix64(seed)
    assert [g.next_u64() for _ in range(5)] == splitmix_reference(seed, 5)


@given(st.integers(0, MASK))
def test_random_is_top_53_bits(seed):
    ref = splitmix_reference(seed, 3)
    g = SplitMix64(seed)
    got = [g.random() for _ in range(3)]
    assert got == [(v >> 11) * 2.0**-53 for v in ref]
    assert all(0.0 <= v < 1.0 for v in got)


@given(st.integers(0, MASK), st.integers(1, 2**62))
def test_below_is_in_range_and_matches_rejection_recipe(seed, k):
    got = SplitMix64(seed).below(k)
    limit = (1 << 63) - ((1 << 63) % k)
    expected = next(v >> 1 for v in splitmix_reference(seed, 64) if v >> 1 < limit) % k
    assert got == expected
    assert 0 <= got < k


def test_below_rejects_nonpositive():
    with pytest.raises(ValueError, match="k >= 1"):
        SplitMix64(1).below(0)


@given(st.integers(0, MASK), st.integers(1, 200))
def test_permutation_is_a_permutation(seed, n):
    p = SplitMix64(seed).permutation(n)
    assert sorted(p.tolist()) == list(range(n))


def test_below_is_roughly_uniform():
    g = SplitMix64(2024)
    counts = np.bincount([g.below(6) for _ in range(60_000)], minlength=6)
    assert counts.min() > 9_500 and counts.max() < 10_500


def test_same_seed_same_stream_and_state_round_trip():
    a, b = SplitMix64(99), SplitMix64(99)
    assert [a.next_u64() for _ in range(10)] == [b.next_u64() for _ in range(10)]
    c = SplitMix64.from_state(state_from_hex(state_to_hex(a.get_state())))
    assert c.random() == a.random()


def test_derive_seed_gives_distinct_streams():
    seeds = {derive_seed(7, s) for s in range(1, 50)}
    assert len(seeds) == 49
    assert derive_seed(7, 1) != derive_seed(8, 1)


@pytest.mark.parametrize("bad", [-1, 2**64, 1.5, "3", True, None])
def test_bad_seeds_are_refused(bad):
    with pytest.raises(ValueError, match="seed must be an integer"):
        SplitMix64(bad)


def test_state_hex_format_is_checked():
    assert state_to_hex(255) == "0x00000000000000ff"
    with pytest.raises(ValueError, match="generator state"):
        state_from_hex("ff")
