"""velogrow.recipes: the chapter 7 model library."""

import numpy as np
import pytest

import velogrow as vg
import velogrow.recipes as recipes

GOOD = [n for n in recipes.list() if n not in recipes.EXPERIMENTAL]


def extent(s):
    p = s.positions
    return p.max(0) - p.min(0)


def test_list_and_describe():
    names = recipes.list()
    for n in ("tomato", "pear", "strawberry", "banana", "apple", "thorned_tomato",
              "deformed_tomato", "roughened_tomato", "mushroom", "branching_sphere"):
        assert n in names
    d = recipes.describe("tomato")
    assert d["params"]["sigma"]["default"] == 2.25
    assert d["params"]["sigma"]["range"][0] < 0.5 < d["params"]["sigma"]["range"][1]


def test_bad_parameters_are_named():
    with pytest.raises(vg.InvalidInputError, match="sigmaa"):
        recipes.build("tomato", sigmaa=1.0)
    with pytest.raises(vg.InvalidInputError, match="outside"):
        recipes.build("tomato", sigma=100.0)
    with pytest.raises(vg.InvalidInputError, match="unknown recipe"):
        recipes.build("durian")


@pytest.mark.parametrize("name", GOOD)
def test_recipe_builds_and_checks(name):
    s = recipes.build(name, seed=1)
    assert s.check().ok
    assert s.num_points > 1000
    assert recipes.describe(name)["status"] == "ok"


@pytest.mark.parametrize("name", sorted(recipes.EXPERIMENTAL))
@pytest.mark.xfail(strict=True, raises=vg.InvariantError,
                   reason="KNOWN DEFECT (issue 5, open): experimental recipe fails check()")
def test_experimental_recipe_still_fails_check(name):
    assert recipes.describe(name)["status"].startswith("experimental")
    recipes.build(name, seed=1).check()


def test_same_seed_same_result_distinct_seeds_differ():
    a = recipes.build("tomato", seed=4)
    b = recipes.build("tomato", seed=4)
    c = recipes.build("tomato", seed=5)
    assert a.num_points == b.num_points
    assert np.array_equal(a.positions, b.positions)
    assert a.num_points != c.num_points or not np.allclose(a.positions, c.positions)


def top_centre_height(s):
    p = s.positions
    near_axis = (np.linalg.norm(p[:, :2], axis=1) < 1.5) & (p[:, 2] > 0)
    return p[near_axis, 2].max()


def test_tomato_has_a_concave_top():
    s = recipes.build("tomato")
    assert top_centre_height(s) < s.positions[:, 2].max() - 2.0


@pytest.mark.xfail(reason="KNOWN DEFECT (issue 5, open): pear shape not tuned yet: no waist", strict=True)
def test_pear_taller_than_wide_with_a_narrower_top():
    s = recipes.build("pear")
    e = extent(s)
    assert e[2] > e[0]
    p = s.positions
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    r = np.linalg.norm(p[:, :2] - p[:, :2].mean(0), axis=1)
    low = r[p[:, 2] < z0 + 0.3 * (z1 - z0)].max()
    high = r[p[:, 2] > z0 + 0.7 * (z1 - z0)].max()
    assert high < 0.8 * low


def test_banana_is_long_and_curved():
    s = recipes.build("banana")
    p = s.positions
    e = extent(s)
    assert e[2] > 1.8 * max(e[0], e[1])
    # The centreline's ends are offset sideways from its middle.
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    mid = p[np.abs(p[:, 2] - (z0 + z1) / 2) < 1.0, :2].mean(0)
    top = p[p[:, 2] > z1 - 2.0, :2].mean(0)
    bot = p[p[:, 2] < z0 + 2.0, :2].mean(0)
    assert np.linalg.norm((top + bot) / 2 - mid) > 1.0


def test_strawberry_lower_half_pulled_down():
    s = recipes.build("strawberry")
    p = s.positions
    assert -p[:, 2].min() > p[:, 2].max() + 3.0


@pytest.mark.xfail(reason="KNOWN DEFECT (issue 5, open): mushroom cap not tuned yet", strict=True)
def test_mushroom_cap_wider_than_stem():
    s = recipes.build("mushroom")
    p = s.positions
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    r = np.linalg.norm(p[:, :2], axis=1)
    cap = r[p[:, 2] > z0 + 0.75 * (z1 - z0)].max()
    stem = np.median(r[np.abs(p[:, 2] - (z0 + 0.4 * (z1 - z0))) < 0.7])
    assert cap > 1.5 * stem


def test_thorned_tomato_is_wider_than_tomato_along_x():
    t = recipes.build("thorned_tomato")
    assert extent(t)[0] > extent(t)[1] + 5.0
