"""The R30A channel in either form (rollwing_ros.bag.r30a): blocks decoded into samples with the
codec's stamps, damaged blocks left out and said, and the stamps and roll rates of a BagData the
same whether its samples came per sample, as blocks or both."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from bag.r30a_bags import FORMS, sweep, write_sweep

from rollwing_ros.bag.r30a import (
    block_definition_matches,
    decode_blocks,
    r30a_roll_rates,
    sample_stamps_ns,
)
from rollwing_ros.bag.reader import read_bag
from rollwing_ros.interfaces.definitions import full_definition
from rollwing_ros.interfaces.r30a_block import ARRAYS, decode, encode
from rollwing_ros.interfaces.stamps import header_seconds

STAMP_NS = 1_797_134_244_228_991_135


def arrays(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        name: rng.normal(size=n) if dtype == "<f8" else rng.integers(0, 3, n).astype(dtype)
        for name, dtype in ARRAYS
    }


def test_sample_stamps_are_the_codecs_for_all_blocks_at_once() -> None:
    rng = np.random.default_rng(1)
    sizes = [0, 1, 7, 20, 333]
    periods = [0.001, 1.0 / 3.0, 0.0013, 1e-4, 0.2]
    firsts = [STAMP_NS + int(v) for v in rng.integers(0, 10**12, len(sizes))]
    datas = [
        encode("r30a", f, p, arrays(n, i))
        for i, (f, p, n) in enumerate(zip(firsts, periods, sizes, strict=True))
    ]
    expected = np.concatenate([decode(d).stamps_ns() for d in datas])
    got = sample_stamps_ns(np.array(firsts), np.array(periods), np.array(sizes))
    np.testing.assert_array_equal(got, expected)
    blocks = decode_blocks(datas)
    np.testing.assert_array_equal(blocks.stamp_ns, expected)
    assert blocks.counts.tolist() == sizes and not blocks.bad
    for name, _ in ARRAYS:
        np.testing.assert_array_equal(
            blocks.fields[name], np.concatenate([decode(d).arrays[name] for d in datas])
        )


def test_a_damaged_block_is_left_out_and_said() -> None:
    good = [encode("r30a", STAMP_NS + i * 10**8, 0.005, arrays(20, i)) for i in range(4)]
    cut = good[1][:-30]
    nan_period = encode("r30a", STAMP_NS, math.nan, arrays(5, 9))
    blocks = decode_blocks([good[0], cut, good[2], nan_period, good[3]])
    assert blocks.counts.tolist() == [20, 0, 20, 0, 20]
    assert [i for i, _ in blocks.bad] == [1, 3]
    assert "ends after" in blocks.bad[0][1] and "nan" in blocks.bad[1][1]
    line = blocks.problem("/r30a/block")
    assert line is not None and line.startswith("/r30a/block: 2 blocks undecodable, left out")
    np.testing.assert_array_equal(
        blocks.stamp_ns, np.concatenate([decode(d).stamps_ns() for d in good[::2] + good[3:]])
    )
    assert decode_blocks([]).problem("/r30a/block") is None and len(decode_blocks([])) == 0


def test_only_the_definition_the_codec_reads_is_taken() -> None:
    text = full_definition("rollwing_msgs/msg/R30ABlock")
    assert block_definition_matches(text)
    assert not block_definition_matches(text.replace("float64[] angle", "float32[] angle"))
    assert not block_definition_matches(text.replace("uint8[] status", "uint8[] status\nint8 x"))
    assert not block_definition_matches(full_definition("rollwing_msgs/msg/R30AChannel"))


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("r30a")
    return {form: write_sweep(d / form, form) for form in FORMS}


def test_roll_rates_are_the_same_from_samples_blocks_or_both(bags: dict[str, Path]) -> None:
    s = sweep()
    ref = read_bag(bags["samples"], ["/r30a"]).topic("/r30a")
    t_ref = np.array([header_seconds(m) for _, m in ref])
    for form in FORMS:
        data = read_bag(bags[form])
        t, rate = r30a_roll_rates(data)
        # exactly the seconds header_seconds gives per sample, in stamp order
        np.testing.assert_array_equal(t, t_ref)
        np.testing.assert_array_equal(rate, s.fields["roll_rate"])
    assert "/r30a/block" in read_bag(bags["both"]).messages


def test_a_block_that_cannot_be_placed_in_time_is_said(bags: dict[str, Path]) -> None:
    data = read_bag(bags["blocks"])
    _, bad = data.topic("/r30a/block")[2]
    bad.sample_period = -0.005
    problems: list[str] = []
    t, _ = r30a_roll_rates(data, problems)
    assert t.shape[0] == len(data.topic("/r30a/block")) * 20 - 20
    assert problems == ["/r30a/block: a block left out (block 2: 20 samples -0.005 s apart)"]
