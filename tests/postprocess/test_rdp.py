"""Registry entry ``rdp``: both variants against their reference libraries, defaults, degenerate input."""

from __future__ import annotations

import numpy as np
import pytest
import rdp as rdp_package
import shapely

from kns_ompl.errors import ConfigError, PathError
from kns_ompl.postprocess import apply, get

# The rdp package calls np.cross on 2-D vectors, which numpy 2 deprecates.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

# A hook: the middle point lies outside the chord [first, last] on its line.
HOOK = np.array([[0.0, 0.0], [3.0, 0.0], [2.0, 0.0]])


@pytest.mark.parametrize("dim", [2, 3])
def test_line_variant_equals_the_rdp_package(dim):
    rng = np.random.default_rng(dim)
    for _ in range(5):
        path = np.cumsum(rng.normal(size=(80, dim)), axis=0)
        for eps in (0.0, 0.5, 2.0):
            np.testing.assert_array_equal(apply("rdp", path, epsilon=eps), rdp_package.rdp(path, epsilon=eps))


def test_segment_variant_equals_shapely_in_2d():
    rng = np.random.default_rng(11)
    for _ in range(5):
        path = np.cumsum(rng.normal(size=(80, 2)), axis=0)
        for eps in (0.5, 2.0):
            expected = shapely.get_coordinates(
                shapely.simplify(shapely.LineString(path), eps, preserve_topology=False))
            np.testing.assert_array_equal(apply("rdp", path, epsilon=eps, variant="segment"), expected)


def test_variants_differ_on_a_hook():
    np.testing.assert_array_equal(apply("rdp", HOOK, epsilon=0.1), HOOK[[0, 2]])
    np.testing.assert_array_equal(apply("rdp", HOOK, epsilon=0.1, variant="segment"), HOOK)


def test_defaults_and_errors():
    assert get("rdp").resolve({}) == {"epsilon": 1.0, "variant": "line", "coords": "position"}
    zigzag = np.array([[0, 0], [1, 0.9], [2, 0]], dtype=float)  # the middle point is 0.9 m off the chord
    np.testing.assert_array_equal(apply("rdp", zigzag), zigzag[[0, 2]])
    np.testing.assert_array_equal(apply("rdp", zigzag, epsilon=0.8), zigzag)
    for n in (0, 1, 2):
        np.testing.assert_array_equal(apply("rdp", zigzag[:n]), zigzag[:n])
    with pytest.raises(ConfigError, match="must be >= 0"):
        apply("rdp", zigzag, epsilon=-1)
    with pytest.raises(ConfigError, match="not one of line, segment"):
        apply("rdp", zigzag, variant="chord")
    with pytest.raises(PathError, match="non-finite"):
        apply("rdp", [[0, 0], [np.inf, 0], [1, 1]])


def test_a_long_path_needs_no_recursion():
    t = np.linspace(0, 200 * np.pi, 200_000)
    out = apply("rdp", np.column_stack([t, np.sin(t)]), epsilon=0.01)
    assert 2 < len(out) < 200_000
