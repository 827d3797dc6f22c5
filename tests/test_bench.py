"""The bench's update timer runs a real stacked gradient step and times it."""

import math

from rlstudy.bench import update_ms


def test_update_ms_times_a_stacked_gradient_step():
    ms = update_ms(2, repeats=1, steps=3)
    assert math.isfinite(ms) and 0.0 < ms < 10_000.0
