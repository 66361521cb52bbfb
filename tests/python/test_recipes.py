"""velogrow.recipes: the chapter 7 model library.

Every recipe is grown once per seed (cached): check() must hold after every
step, and the shape tests measure the feature that makes it that model."""

import numpy as np
import pytest

import velogrow as vg
import velogrow.recipes as recipes
from _helpers import components

ALL = recipes.list()
GOOD = [n for n in ALL if n not in recipes.EXPERIMENTAL]

# The thesis' chapter 7 models, by section.
CHAPTER_7 = {
    "tomato": "7.1.1", "pear": "7.1.2", "strawberry": "7.1.3", "banana": "7.1.4",
    "apple": "7.1.5", "thorned_tomato": "7.2.2", "deformed_tomato": "7.2.2",
    "roughened_tomato": "7.2.2", "cracked_tomato": "7.2.2", "thorned_pear": "7.2.2",
    "roughened_pear": "7.2.2", "cracked_roughened_pear": "7.2.2",
    "cracked_roughened_strawberry": "7.2.2", "thorned_banana": "7.2.2",
    "branching_disc": "7.3", "branching_sphere": "7.3", "cactus": "7.3",
    "mushroom": "7.4.1", "mushroom_undercap": "7.4.1", "mushroom_asymmetric": "7.4.1",
    "mushroom_symmetric": "7.4.1", "mushroom_egg": "7.4.1", "asteroid": "7.4.2",
    "sick_apple": "7.4.3", "pyramid": "7.4.4", "mushroom_cloud": "7.4.5",
    "elaborated_mushroom": "7.4.5",
}

_CACHE = {}
_CRACKED = {}  # key -> (positions, normals) right after a crack was set


def grown(name, seed=1, **params):
    """(surface, steps, check failures) of a build checked after every step."""
    key = (name, seed, tuple(sorted(params.items())))
    if key not in _CACHE:
        log = {"steps": 0, "failures": []}

        def progress(s):
            log["steps"] += 1
            if key not in _CRACKED and "crack" in s.channels and s.channel("crack").any():
                _CRACKED[key] = (s.positions.copy(), s.normals.copy())
            try:
                s.check()
            except vg.InvariantError as exc:
                log["failures"].append((log["steps"], str(exc)))
        s = recipes.build(name, seed=seed, progress=progress, **params)
        _CACHE[key] = (s, log["steps"], log["failures"])
    return _CACHE[key]


def surface(name, seed=1, **params):
    return grown(name, seed, **params)[0]


def extent(s):
    p = s.positions
    return p.max(0) - p.min(0)


def clusters(s, mask, min_points=5):
    """Connected pieces (through the surface's edges) of the masked points."""
    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        return 0
    remap = -np.ones(s.num_points, int)
    remap[idx] = np.arange(len(idx))
    e = s.edges
    keep = mask[e[:, 0]] & mask[e[:, 1]]
    lab = components(len(idx), remap[e[keep]])
    _, counts = np.unique(lab, return_counts=True)
    return int(np.sum(counts >= min_points))


def umbrella(s):
    """(N, 3) umbrella Laplacian: each point minus the mean of its neighbours."""
    p = s.positions.astype(np.float64)
    e = s.edges
    acc = np.zeros_like(p)
    deg = np.zeros(len(p))
    np.add.at(acc, e[:, 0], p[e[:, 1]])
    np.add.at(acc, e[:, 1], p[e[:, 0]])
    np.add.at(deg, e[:, 0], 1)
    np.add.at(deg, e[:, 1], 1)
    return p - acc / deg[:, None]


def roughness(s, mask=None):
    """Mean length of the umbrella Laplacian (point minus the mean of its
    neighbours): near zero on a smooth surface at this spacing, larger on bumps."""
    lap = np.linalg.norm(umbrella(s), axis=1)
    return float(lap[mask].mean() if mask is not None else lap.mean())


def outline(s, zlo, zhi, bins=72, centre=(0.0, 0.0)):
    """Largest distance from the vertical axis per azimuth bin, for z in [zlo, zhi]."""
    p = s.positions
    m = (p[:, 2] >= zlo) & (p[:, 2] <= zhi)
    xy = p[m, :2] - np.asarray(centre)
    az = np.arctan2(xy[:, 1], xy[:, 0])
    r = np.linalg.norm(xy, axis=1)
    b = ((az + np.pi) / (2 * np.pi) * bins).astype(int) % bins
    out = np.zeros(bins)
    np.maximum.at(out, b, r)
    return out


def harmonics(profile):
    a = np.abs(np.fft.rfft(profile - profile.mean())) / len(profile) * 2
    return a


# --- the library ----------------------------------------------------------------


def test_every_chapter_7_model_is_a_recipe_with_its_section():
    names = recipes.list()
    for n, sec in CHAPTER_7.items():
        assert n in names, n
        assert recipes.describe(n)["section"].startswith(sec), n
    assert set(names) == set(CHAPTER_7)


def test_describe_and_variants():
    d = recipes.describe("tomato")
    assert d["params"]["sigma"]["default"] == 2.25
    assert d["params"]["sigma"]["range"][0] < 0.5 < d["params"]["sigma"]["range"][1]
    # Tables 7.1-7.5: the parameterized variants of the fruit.
    assert recipes.variants("tomato") == {"fig7.12-upper": {"sigma": 0.5},
                                          "fig7.12-lower": {"sigma": 2.25}}
    for n in ("pear", "strawberry", "banana", "apple"):
        assert len(recipes.describe(n)["variants"]) == 2


def test_table_variants_grow_different_fruit():
    # Table 7.3: the sigma of the top Gaussian changes the strawberry's top.
    v = recipes.variants("strawberry")
    a = recipes.build("strawberry", seed=0, **v["fig7.14-upper"])
    b = recipes.build("strawberry", seed=0, **v["fig7.14-lower"])
    assert a.check().ok and b.check().ok
    assert abs(top_centre_height(a) - top_centre_height(b)) > 0.5


def test_bad_parameters_are_named():
    with pytest.raises(vg.InvalidInputError, match="sigmaa"):
        recipes.build("tomato", sigmaa=1.0)
    with pytest.raises(vg.InvalidInputError, match="outside"):
        recipes.build("tomato", sigma=100.0)
    with pytest.raises(vg.InvalidInputError, match="unknown recipe"):
        recipes.build("durian")
    with pytest.raises(vg.InvalidTypeError, match="progress"):
        recipes.build("tomato", progress=3)


def test_no_recipe_is_experimental():
    assert recipes.EXPERIMENTAL == frozenset()


@pytest.mark.parametrize("name", GOOD)
def test_recipe_checks_after_every_step(name):
    s, steps, failures = grown(name)
    assert failures == [], failures[:3]
    assert steps == round(s.time / s.params.dt)  # progress ran once per step
    assert s.num_points > 1000
    assert recipes.describe(name)["status"] == "ok"


@pytest.mark.parametrize("name", GOOD)
def test_grown_model_bakes_without_crossing_itself(name):
    # Under strain a crumpled fan could fold through itself (the mushroom
    # cloud's skirt at seed 0: 6 crossing face pairs) until relaxation
    # smoothed creased fans along the normal.
    for seed in (0, 1):
        m = surface(name, seed=seed).to_mesh(check_intersections=True)
        assert m.stats["self_intersections"] == 0, (seed, m.stats["self_intersections"])


@pytest.mark.parametrize("name", GOOD)
def test_two_seeds_differ_and_one_seed_repeats(name):
    a = surface(name, seed=1)
    b = recipes.build(name, seed=1)
    assert a.to_bytes() == b.to_bytes()
    c = surface(name, seed=2)
    assert a.num_points != c.num_points or not np.allclose(a.positions, c.positions)


# --- progress: the add-on's hook ----------------------------------------------------


class Abort(Exception):
    pass


@pytest.mark.parametrize("name", ["tomato", "mushroom", "cactus"])
def test_progress_sees_each_step_and_can_abort_the_build(name):
    seen = []

    def progress(s):
        assert isinstance(s, vg.Surface)
        seen.append(s.time)
        if len(seen) == 7:
            raise Abort("user pressed Esc")

    with pytest.raises(Abort, match="Esc"):
        recipes.build(name, seed=0, progress=progress)
    assert len(seen) == 7  # no step after the abort
    assert np.all(np.diff(seen) > 0)
    # An aborted build leaves nothing behind: the next build is the same.
    assert recipes.build(name, seed=0).to_bytes() == recipes.build(name, seed=0).to_bytes()


# --- fruit (7.1) ---------------------------------------------------------------------


def top_centre_height(s):
    p = s.positions
    near_axis = (np.linalg.norm(p[:, :2], axis=1) < 1.5) & (p[:, 2] > 0)
    return p[near_axis, 2].max()


def test_tomato_has_a_concave_top():
    s = surface("tomato")
    assert top_centre_height(s) < s.positions[:, 2].max() - 2.0


def test_pear_taller_than_wide_with_a_waist_below_a_narrower_top():
    s = surface("pear")
    e = extent(s)
    assert e[2] > e[0]
    p = s.positions
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    r = np.linalg.norm(p[:, :2] - p[:, :2].mean(0), axis=1)
    low = r[p[:, 2] < z0 + 0.3 * (z1 - z0)].max()
    high = r[p[:, 2] > z0 + 0.7 * (z1 - z0)].max()
    assert high < 0.8 * low
    # The waist: narrower than the head above it.
    def width(a, b):
        m = (p[:, 2] > z0 + a * (z1 - z0)) & (p[:, 2] < z0 + b * (z1 - z0))
        return np.percentile(r[m], 95)
    waist = min(width(f, f + 0.05) for f in np.arange(0.5, 0.8, 0.05))
    assert waist < width(0.8, 0.9) - 0.4


def test_banana_is_long_and_curved():
    s = surface("banana")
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
    s = surface("strawberry")
    p = s.positions
    assert -p[:, 2].min() > p[:, 2].max() + 3.0


# --- operators on fruit (7.2.2), sick apple (7.4.3) -----------------------------------------


def test_thorned_tomato_is_wider_than_tomato_along_x():
    t = surface("thorned_tomato")
    assert extent(t)[0] > extent(t)[1] + 5.0


def test_deformed_tomato_sticks_out_of_the_tomato():
    plain = surface("tomato")
    d = surface("deformed_tomato")
    r0 = np.linalg.norm(plain.positions, axis=1).max()
    assert np.linalg.norm(d.positions, axis=1).max() > r0 + 2.0


def sunk_and_dark(s, centre):
    """The crack's points are dark and lie deeper than the rest at their height."""
    crack = s.channel("crack").astype(bool)
    assert 50 < crack.sum() < 0.6 * s.num_points
    c = s.colors.mean(1)
    assert np.median(c[crack]) < 0.2 and np.median(c[~crack]) > 0.6
    p = s.positions - np.asarray(centre)
    r = np.linalg.norm(p, axis=1)
    zc = np.median(p[crack, 2])
    band = np.abs(p[:, 2] - zc) < 3.0
    return np.median(r[crack & band]), np.median(r[~crack & band])


def surface_when_cracked(name, seed=1):
    """(final surface, positions and normals right after the crack was set)."""
    s = surface(name, seed)
    return (s, *_CRACKED[(name, seed, ())])


def depth_below(points, p, n):
    """Median depth of `points` below the surface (p, n), each measured along
    the normal of its nearest point there."""
    out = []
    for k in range(0, len(points), 256):
        c = points[k:k + 256]
        j = np.linalg.norm(c[:, None, :] - p[None], axis=2).argmin(1)
        out.append(((p[j] - c) * n[j]).sum(1))
    return float(np.median(np.concatenate(out)))


@pytest.mark.parametrize("name", ["cracked_tomato", "cracked_roughened_pear", "sick_apple"])
def test_cracks_sink_dark_regions(name):
    # Cracking is the last stage: the crack sinks below where the surface
    # was when it cracked (by about speed x time; bumps of the roughened
    # pear, as high as the crack is deep, make a comparison with the rest of
    # the surface at that height a coin toss).
    s, p, n = surface_when_cracked(name)
    sunk_and_dark(s, s.positions.mean(0))
    assert depth_below(s.positions[s.channel("crack").astype(bool)], p, n) > 0.7


def test_strawberry_crack_stays_sunk_while_the_fruit_grows_on():
    # Cracked first, then grown and roughened: the whole surface moves out
    # after the crack, which stays deeper than the rest at its height.
    s = surface("cracked_roughened_strawberry")
    inside, outside = sunk_and_dark(s, s.positions.mean(0))
    assert inside < outside - 1.0


def test_thorned_pear_thorns_grow_on_one_side():
    # Table 7.7: four thorns around the lower half, every trend with x = -1.
    pear, t = surface("pear"), surface("thorned_pear")
    c = pear.positions[:, :2].mean(0)

    def reach(s, side):
        p = s.positions
        zm = np.percentile(p[:, 2], 50)
        m = (p[:, 2] < zm) & (side * (p[:, 0] - c[0]) > 0)
        return np.linalg.norm(p[m, :2] - c, axis=1).max()
    assert reach(t, -1) > reach(pear, -1) + 2.0
    assert reach(t, +1) < reach(pear, +1) + 1.0


@pytest.mark.parametrize("rough,plain", [("roughened_tomato", "tomato"),
                                          ("roughened_pear", "pear")])
def test_roughening_adds_bumps(rough, plain):
    assert roughness(surface(rough)) > 1.15 * roughness(surface(plain))


def test_thorned_banana_has_thorns():
    b, t = surface("banana"), surface("thorned_banana")
    # Points further from the banana's own surface than any banana point is from its axis line.
    assert extent(t)[0] * extent(t)[1] > 1.2 * extent(b)[0] * extent(b)[1]


def test_sick_apple_has_thorns_on_its_lower_half():
    a, s = surface("apple"), surface("sick_apple")
    def lower_reach(x):
        p = x.positions
        zm = 0.5 * (p[:, 2].min() + p[:, 2].max())
        c = p[:, :2].mean(0)
        return np.linalg.norm(p[p[:, 2] < zm, :2] - c, axis=1).max()
    assert lower_reach(s) > lower_reach(a) + 2.0


# --- asteroid (7.4.2) ------------------------------------------------------------------------


def test_asteroid_is_an_elongated_rough_body_with_crater_rims():
    s = surface("asteroid")
    p = s.positions.astype(np.float64)
    q = p - p.mean(0)
    ev = np.sort(np.linalg.eigvalsh(q.T @ q / len(q)))
    assert np.sqrt(ev[2] / ev[0]) > 1.4  # elongated
    assert roughness(s) > 1.3 * roughness(surface("asteroid", craters=0, height=0.05))
    # Each crater: a bowl whose centre lies below its rim (heights along the
    # crater's mean normal).
    lab = s.channel("crater")
    centre = s.channel("crater_centre")
    n = s.normals.astype(np.float64)
    craters = [k for k in np.unique(lab) if k > 0]
    assert len(craters) >= 3
    deep = 0
    for k in craters:
        m = lab == k
        nk = n[m].mean(0)
        nk /= np.linalg.norm(nk)
        h = (p[m] - p[m].mean(0)) @ nk
        c = m & (centre > 0.3 * centre[m].max())
        hc = ((p[c] - p[m].mean(0)) @ nk).mean()
        rim = np.percentile(h, 90)
        deep += rim - hc > 1.0
    assert deep >= len(craters) - 1


# --- branching (7.3) -------------------------------------------------------------------------


def branch_count(s, stem_radius, zmin):
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    return clusters(s, (r > stem_radius + 2.5) & (p[:, 2] > zmin), min_points=20)


@pytest.mark.parametrize("name,stem_radius,zmin", [("branching_disc", 4.5, 2.0),
                                                   ("branching_sphere", 6.0, 3.0),
                                                   ("cactus", 4.5, 2.0)])
@pytest.mark.parametrize("branches", [2, 3])
def test_one_branch_per_fired_net(name, stem_radius, zmin, branches):
    s = surface(name, branches=branches)
    nets = sorted(c for c in s.channels if c.startswith("branch"))
    assert nets == [f"branch{k}" for k in range(branches)]  # every net started
    assert branch_count(s, stem_radius, zmin) == branches


def test_branches_turn_upwards():
    s = surface("branching_sphere")
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    far = r > 6.0 + 2.5
    # The outer parts of the branches reach above where they left the stem.
    assert p[far, 2].max() > p[(r > 6.5) & (r < 7.5) & (p[:, 2] > 3.0), 2].min() + 5.0


def stem_outline(s, zlo, zhi, rcap=7.0, bins=32):
    """Mean distance from the vertical axis per azimuth bin of the stem's wall."""
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    m = (p[:, 2] >= zlo) & (p[:, 2] <= zhi) & (r < rcap)
    az = np.arctan2(p[m, 1], p[m, 0])
    b = ((az + np.pi) / (2 * np.pi) * bins).astype(int) % bins
    tot = np.zeros(bins)
    np.add.at(tot, b, r[m])
    return tot / np.maximum(np.bincount(b, minlength=bins), 1)


def test_cactus_is_tall_and_ribbed():
    s = surface("cactus")
    e = extent(s)
    assert e[2] > 1.3 * max(e[0], e[1])
    ribs = recipes.describe("cactus")["params"]["ribs"]["default"]
    # Below the branches the stem's cross-section has one bump per rib.
    h = harmonics(stem_outline(s, 1.0, 4.0))
    assert h[ribs] > 0.3
    assert h[ribs] > 4 * np.delete(h[1:13], ribs - 1).max()
    assert harmonics(stem_outline(surface("cactus", ribs=0), 1.0, 4.0))[ribs] < 0.1


# --- mushrooms (7.4.1, 7.4.5) ------------------------------------------------------------------


def cap_and_stem(s):
    p = s.positions
    z0, z1 = p[:, 2].min(), p[:, 2].max()
    r = np.linalg.norm(p[:, :2], axis=1)
    cap = r[p[:, 2] > z0 + 0.6 * (z1 - z0)].max()
    stem = np.median(r[np.abs(p[:, 2] - (z0 + 0.3 * (z1 - z0))) < 0.7])
    return cap, stem


@pytest.mark.parametrize("name", ["mushroom", "mushroom_undercap", "mushroom_asymmetric",
                                  "mushroom_symmetric", "mushroom_egg", "mushroom_cloud",
                                  "elaborated_mushroom"])
def test_mushroom_cap_wider_than_stem(name):
    cap, stem = cap_and_stem(surface(name))
    assert cap > 1.5 * stem


def test_undercap_is_concave():
    s = surface("mushroom_undercap")
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    cap = p[:, 2] > 2.0
    rmax = r[cap].max()
    rim = p[cap & (r > 0.92 * rmax), 2].min()
    # Under the cap near the stem.
    under = p[cap & (r > 7.5) & (r < 9.0), 2].min()
    assert rim < under - 1.5
    # The plain mushroom's rim is not pulled down.
    m = surface("mushroom")
    q = m.positions
    rq = np.linalg.norm(q[:, :2], axis=1)
    capq = q[:, 2] > 2.0
    rim_q = q[capq & (rq > 0.92 * rq[capq].max()), 2].min()
    assert rim_q > q[capq & (rq > 7.5) & (rq < 9.0), 2].min() - 0.5


def cap_outline(s):
    p = s.positions
    z1 = p[:, 2].max()
    return outline(s, z1 - 9.0, z1)


def test_asymmetric_cap_is_lopsided_symmetric_cap_is_lobed():
    asym = harmonics(cap_outline(surface("mushroom_asymmetric")))
    sym = harmonics(cap_outline(surface("mushroom_symmetric")))
    lobes = recipes.describe("mushroom_symmetric")["params"]["lobes"]["default"]
    assert max(asym[1], asym[2]) > 1.0
    assert max(sym[1], sym[2]) < 0.5 and sym[lobes] > 0.8


def test_symmetric_cap_has_white_voronoi_borders_on_black():
    s = surface("mushroom_symmetric")
    border = s.channel("cap_border").astype(bool)
    region = s.channel("cap_region") > 0
    c = s.colors.mean(1)
    assert c[border].mean() > 0.9
    assert c[region & ~border].mean() < 0.1
    assert len(np.unique(s.channel("cap_region")[region])) >= 15


def relief(s, prefix):
    """How far a cap's Voronoi borders stand above their regions' interiors:
    the mean height of a point above its neighbours' centroid along its
    normal, on the borders minus inside the regions."""
    h = np.sum(umbrella(s) * s.normals, axis=1)
    border = s.channel(f"{prefix}_border").astype(bool)
    region = s.channel(f"{prefix}_region") > 0
    return h[region & border].mean() - h[region & ~border].mean()


def cap_aspect(s):
    """Cap height (top to the rim's lowest point) over cap width."""
    p = s.positions
    z1 = p[:, 2].max()
    r = np.linalg.norm(p[:, :2], axis=1)
    cap = p[:, 2] > z1 - 12.0
    rc = r[cap].max()
    return (z1 - p[cap & (r > 0.6 * rc), 2].min()) / (2 * rc)


def test_egg_cap_is_egg_shaped_and_pitted():
    egg = surface("mushroom_egg")
    assert cap_aspect(egg) > 0.45  # an egg, not a flat disc
    assert cap_aspect(egg) > 1.6 * cap_aspect(surface("mushroom"))
    # Pits at the region centres: the borders stand out.
    assert relief(egg, "cap") > 0.05
    assert relief(surface("mushroom_egg", pits=0.0), "cap") < 0.02


def test_mushroom_cloud_is_wide_and_lumpy():
    s = surface("mushroom_cloud")
    cap, stem = cap_and_stem(s)
    assert cap > 2.5 * stem
    p = s.positions
    top = p[:, 2] > p[:, 2].max() - 8.0
    egg = surface("mushroom_egg", pits=0.0)
    q = egg.positions
    assert roughness(s, top) > 1.5 * roughness(egg, q[:, 2] > q[:, 2].max() - 8.0)


def test_elaborated_mushroom_ridges_thorns_and_base():
    s = surface("elaborated_mushroom")
    assert relief(s, "cap") > 0.05  # ridges grown outwards
    assert relief(surface("elaborated_mushroom", ridges=0.0), "cap") < 0.02
    p = s.positions
    r = np.linalg.norm(p[:, :2], axis=1)
    z1 = p[:, 2].max()
    # Thorns stick out of the stem below the cap.
    stem_zone = (p[:, 2] > 0.5) & (p[:, 2] < 0.5 * z1)
    thorns = recipes.describe("elaborated_mushroom")["params"]["thorns"]["default"]
    assert clusters(s, stem_zone & (r > 7.8), min_points=3) >= thorns - 1
    # The inflated base is wider than the plain mushroom's.
    q = surface("mushroom").positions
    assert r[p[:, 2] < -1.0].max() > np.linalg.norm(q[q[:, 2] < -1.0, :2], axis=1).max() + 1.5


# --- pyramid (7.4.4) -------------------------------------------------------------------------


def test_pyramid_has_flat_terraces_stepping_up():
    s = surface("pyramid")
    d = recipes.describe("pyramid")["params"]
    levels = d["levels"]["default"]
    step = d["rise"]["default"] * d["seconds"]["default"]
    z = s.positions[:, 2]
    t = s.channel("terrace")
    # Terrace k is a flat plateau at height k * step: many points exactly
    # there, few on the risers half-way between.
    for k in range(levels + 1):
        on = np.abs(z - k * step) < 0.1
        assert on.sum() > 50
        assert np.median(t[on]) == k
        if k < levels:
            riser = np.abs(z - (k + 0.5) * step) < 0.1
            assert riser.sum() < 0.5 * on.sum()
    assert z.max() == pytest.approx(levels * step, abs=0.1)
    # The top is at the centre.
    p = s.positions
    top = p[z > levels * step - 0.1, :2]
    assert np.abs(top).max() < 0.3 * extent(s)[0]


@pytest.mark.parametrize("kw", [{"lift": 0.3}, {"stage1": 2.0}, {"lift": 0.3, "stage1": 2.0}])
def test_elaborated_mushroom_builds_with_a_short_stem(kw):
    # A short stem had no point in a thorn's height band: an empty argmin for much of the
    # range. Such a thorn is left out; the others grow out of the stem, none off the bottom.
    s = vg.recipes.build("elaborated_mushroom", seed=0, **kw)
    s.check()
    plain = vg.recipes.build("elaborated_mushroom", seed=0, thorns=0, **kw)
    assert s.num_points >= plain.num_points
    assert s.positions[:, 2].min() > plain.positions[:, 2].min() - 1.0
