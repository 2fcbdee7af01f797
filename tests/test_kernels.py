"""The compiled kernels against plain numpy statements of the same rules."""

import numpy as np
import pytest

from bipedal_mj.contacts import LegContacts


def listener_reference(state, sensors, first, n_tiles, box2d, placed):
    """Box2D's contact listener over one control step, as array statements (the numpy code
    the kernel replaced)."""
    flags, touching_before, pieces_before, spawn = state
    n, substeps, width = sensors.shape

    def touching_of(rows):
        return (rows[:, first : first + 2 * n_tiles] > 0).reshape(len(rows), 2, n_tiles)

    touching = touching_of(sensors[:, 0])
    if not box2d:
        return touching.any(axis=-1), touching, placed.copy(), np.zeros_like(spawn)
    same = (placed == pieces_before)[:, None, :]
    began = (touching & ~(touching_before & same)).any(axis=-1)
    ended = (touching_before & ~(touching & same)).any(axis=-1) | spawn[:, None]
    flags = np.where(ended, False, np.where(began, True, flags))
    later = touching_of(sensors[:, 1:].reshape(n * (substeps - 1), width))
    landed = later.reshape(n, substeps - 1, 2, n_tiles).any(axis=1) & ~touching
    return flags | landed.any(axis=-1), touching | landed, placed.copy(), np.zeros_like(spawn)


@pytest.mark.parametrize("box2d", [True, False], ids=["box2d", "touching"])
def test_contact_listener_kernel_equals_the_array_rules(box2d):
    rng = np.random.default_rng(0)
    n, n_tiles, substeps, first = 5, 6, 5, 3
    width = first + 2 * n_tiles + 2
    legs = LegContacts(n, n_tiles, slice(first, first + 2 * n_tiles), box2d)
    start = rng.random((n, width)) < 0.2
    pieces = rng.integers(0, 4, (n, n_tiles))
    legs.reset(np.arange(n), start.astype(float), pieces)
    state = legs.get_state()
    seen = set()
    for _ in range(300):
        # Sparse contacts that mostly persist, and tiles that now and then change piece.
        sensors = (rng.random((n, substeps, width)) < 0.03).astype(float)
        pieces = np.where(rng.random((n, n_tiles)) < 0.1, rng.integers(0, 4, (n, n_tiles)), pieces)
        want = listener_reference(state, sensors, first, n_tiles, box2d, pieces)
        legs.update(sensors, pieces)
        state = legs.get_state()
        for got, expected in zip(state, want, strict=True):
            np.testing.assert_array_equal(got, expected)
        seen.update(state[0].ravel().tolist())
    assert seen == {False, True}  # both flag values were exercised
