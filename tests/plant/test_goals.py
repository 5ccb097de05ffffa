"""The goal layout: positions, names, and `at_goal` against the brute-force distance test."""

import math

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from proactive_hri.plant.errors import PlantConfigError
from proactive_hri.plant.goals import GoalLayout


def test_three_goals_half_a_metre_away_forty_degrees_apart():
    g = GoalLayout()
    assert g.names == ("g1", "g2", "g3")
    for (x, y), angle in zip(g.positions, (-40, 0, 40)):
        assert math.hypot(x, y) == pytest.approx(0.5)
        assert math.degrees(math.atan2(y, x)) == pytest.approx(angle)
    assert g.index("g3") == 2 and g.index(0) == 0


@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(0.1, 2.0), st.floats(0.001, 0.3))
def test_at_goal_is_the_brute_force_site_test(x, y, distance, radius):
    assume(radius < distance * math.sin(math.radians(20)))  # sites apart (40 degrees apart at `distance`)
    g = GoalLayout(distance=distance, site_radius=radius)
    inside = [i for i, (gx, gy) in enumerate(g.positions) if (x - gx) ** 2 + (y - gy) ** 2 <= radius ** 2]
    assert g.at_goal(x, y) == (inside[0] if inside else None)
    gx, gy = g.positions[1]
    assert g.at_goal(gx, gy) is not None  # a centre is always on a site (the first, where sites overlap)


@pytest.mark.parametrize("kwargs, key", [({"distance": -0.5}, "distance"), ({"site_radius": 0.0}, "site_radius"),
                                         ({"angles_deg": ()}, "angles_deg")])
def test_bad_layouts_name_their_key(kwargs, key):
    with pytest.raises(PlantConfigError) as err:
        GoalLayout(**kwargs)
    assert err.value.key == key


@given(distance=st.floats(0.01, 10.0), radius=st.floats(0.001, 1.0),
       angles=st.lists(st.floats(-180, 180), min_size=1, max_size=12))
def test_sites_that_overlap_or_hold_the_start_are_refused(distance, radius, angles):
    points = [(distance * math.cos(math.radians(a)), distance * math.sin(math.radians(a))) for a in angles]
    apart = min((math.dist(p, q) for i, p in enumerate(points) for q in points[i + 1:]), default=math.inf)
    bad = radius >= distance or apart <= 2 * radius
    try:
        layout = GoalLayout(distance=distance, angles_deg=tuple(angles), site_radius=radius)
    except PlantConfigError as err:
        assert bad, err
        assert err.key in ("site_radius", "angles_deg") and "goals." in str(err)
    else:
        assert not bad
        assert layout.at_goal(0.0, 0.0) is None  # the start is on no site
        for i, (gx, gy) in enumerate(layout.positions):
            assert layout.at_goal(gx, gy) == i  # each centre is on its own site alone


def test_unknown_goal_names_the_layout():
    with pytest.raises(ValueError, match="the layout has g1, g2, g3"):
        GoalLayout().index("g4")
