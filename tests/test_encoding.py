"""Encoders: every cell of Tables 1 and 4, sensor faults, thermometer and one-hot."""

import numpy as np
import pytest

from wisardq.encoding import (
    TABLE1,
    TABLE4,
    OneHotEncoder,
    ThermometerEncoder,
    as_grid,
    encode_ev3,
    encode_sonar13,
)

# Table 1 transcribed independently as strings: "5<" = S5 <= t, "0>" = S0 > t, "0" = fixed 0.
TABLE1_TEXT = [
    ["5<", "0>", "6<", "7<", "12>"],
    ["4<", "1>", "0", "8<", "11>"],
    ["3<", "2>", "0", "9<", "10>"],
    ["2<", "3>", "0", "10<", "9>"],
    ["1<", "4>", "0", "11<", "8>"],
    ["0<", "5>", "6>", "12<", "7>"],
]


def test_table1_transcription_matches():
    for r in range(6):
        for c in range(5):
            cell = TABLE1[r][c]
            text = TABLE1_TEXT[r][c]
            assert (cell is None) == (text == "0")
            if cell is not None:
                assert cell == (int(text[:-1]), "le" if text[-1] == "<" else "gt")


@pytest.mark.parametrize("sensor", range(13))
def test_table1_every_cell_for_each_sensor_alone_near(sensor):
    t = 0.5
    ranges = np.full(13, 1.0)
    ranges[sensor] = 0.2  # only this sonar sees something within t
    grid = as_grid(encode_sonar13(ranges, t))
    for r in range(6):
        for c in range(5):
            text = TABLE1_TEXT[r][c]
            if text == "0":
                expected = 0
            else:
                s, le = int(text[:-1]), text[-1] == "<"
                near = s == sensor
                expected = int(near == le)
            assert grid[r, c] == expected, (r, c)


def test_table1_pattern_always_has_13_ones_and_threshold_is_inclusive():
    rng = np.random.default_rng(0)
    for _ in range(50):
        assert encode_sonar13(rng.uniform(0, 2, 13), 0.7).sum() == 13
    ranges = np.full(13, 0.5)
    bits = as_grid(encode_sonar13(ranges, 0.5))
    assert bits[0, 0] == 1  # S5 <= t holds at equality


def test_table1_faulty_ranges_read_as_no_echo():
    ranges = np.full(13, 0.1)
    ranges[6] = np.nan
    ranges[7] = -1.0
    ranges[8] = np.inf
    g = as_grid(encode_sonar13(ranges, 0.5))
    assert g[0, 2] == 0 and g[5, 2] == 1  # S6: not near, far
    assert g[0, 3] == 0 and g[5, 4] == 1  # S7
    assert g[1, 3] == 0 and g[4, 4] == 1  # S8


def letters(distance, left, right):
    x = 0 <= distance < 30
    return {"L": left, "R": right, "X": x, "Y": not x, "0": False}


@pytest.mark.parametrize("distance", [0.0, 10.0, 29.99, 30.0, 100.0, 255.0, float("nan"), -4.0])
@pytest.mark.parametrize("left", [False, True])
@pytest.mark.parametrize("right", [False, True])
def test_table4_every_cell(distance, left, right):
    grid = as_grid(encode_ev3(distance, left, right))
    on = letters(distance, left, right)
    for r, row in enumerate(TABLE4):
        for c, ch in enumerate(row):
            assert grid[r, c] == int(on[ch]), (r, c, ch)


def test_table4_layout_is_the_papers():
    assert TABLE4 == ("LLL00", "L00XX", "LX0XR", "XX00R", "0YRRR", "YYYYY")


def test_thermometer_keeps_neighbours_close():
    enc = ThermometerEncoder([0.0, -1.0], [1.0, 1.0], resolution=4)
    a, b, far = enc([0.5, 0.0]), enc([0.55, 0.05]), enc([1.0, -1.0])
    assert enc.bits == 8 and a.dtype == np.uint8
    assert np.sum(a != b) < np.sum(a != far)
    assert enc([5.0, 5.0]).tolist() == [1] * 8  # clipped
    with pytest.raises(ValueError, match="finite"):
        ThermometerEncoder([0.0], [np.inf])


def test_one_hot():
    enc = OneHotEncoder(4, copies=2)
    assert enc(2).tolist() == [0, 0, 1, 0, 0, 0, 1, 0]
    with pytest.raises(ValueError, match="outside"):
        enc(4)
