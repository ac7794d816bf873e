"""One seed, the same numbers in every command that draws from it."""

from __future__ import annotations

import numpy as np
import pytest

from testbed.errors import InputError
from testbed.seeds import streams


def test_streams_are_the_seed_sequence_children_in_their_documented_order():
    children = np.random.SeedSequence(42).spawn(5)
    named = streams(42)
    for stream, child in zip(
        (named.truth, named.measurement_noise, named.planner, named.monte_carlo, named.compensation),
        children, strict=True
    ):
        assert stream.spawn_key == child.spawn_key and stream.entropy == child.entropy
    # the first four draw what they drew before the fifth was added
    first_four = np.random.SeedSequence(42).spawn(4)
    assert [c.generate_state(2).tolist() for c in first_four] == \
        [c.generate_state(2).tolist() for c in children[:4]]


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_a_seed_must_be_a_non_negative_integer(seed):
    with pytest.raises(InputError, match="non-negative integer"):
        streams(seed)
