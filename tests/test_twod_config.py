"""2D cases as data: strict loading, round trips, the built-ins as docs/equations.md (2D cases) states them."""

from __future__ import annotations

import copy

import pytest

from pipeline import cases
from pipeline.config import Case, ConfigError, RunConfig
from pipeline.twod.cases import BUILTIN
from pipeline.twod.config import Case2D, case_from_dict

NAMES_2D = ("test1-2d", "test2-2d", "test3-2d", "noh-2d", "impact-2d")


def _small() -> dict:
    """A small valid 2D case (two rectangles over a periodic y-period, a disc cut into them)."""
    return {
        "dimension": 2,
        "materials": {"gas": {"eos": "ideal", "gamma": 1.4}},
        "regions": [
            {"shape": "rect", "x0": 0.0, "x1": 0.5, "material": "gas", "rho": 1.0, "P": 1.0},
            {"shape": "rect", "x0": 0.5, "x1": 1.0, "material": "gas", "rho": 0.125, "P": 0.1},
            {"shape": "disc", "cx": 0.25, "cy": 0.05, "r": 0.02, "material": "gas", "rho": 2.0, "e": 1.0},
        ],
        "width": 0.1,
        "boundaries": {"bottom": "periodic", "top": "periodic"},
        "t_end": 0.1,
        "spacing": 0.01,
        "mass": 1e-4,
        "window": {"kind": "planar", "x": [0.0, 1.0]},
    }


@pytest.mark.parametrize("name", NAMES_2D)
def test_builtins_round_trip_through_their_dict(name):
    case = cases.get(name)
    assert isinstance(case, Case2D)
    d = case.to_dict()
    assert d["dimension"] == 2
    assert Case2D.from_dict(name, d) == case
    # a RunConfig's canonical JSON rebuilds the same case (material order aside: JSON sorts the
    # materials mapping, as for 1D cases) and the same run_id
    run = cases.make_run(name, layout="equal-spacing")
    again = RunConfig.from_json(run.to_json())
    assert isinstance(again.case, Case2D)
    assert again.run_id == run.run_id
    assert again.case.to_dict() == run.case.to_dict()


def test_extruded_cases_follow_their_definition():
    """docs/equations.md, 2D cases: the 1D cases in x, periodic in y with period 0.05, free in x."""
    for name, one in (("test1-2d", "test1"), ("test2-2d", "test2"), ("test3-2d", "test3")):
        c2, c1 = cases.get(name), cases.get(one)
        box = c2.box
        assert (box.ymin, box.ymax) == (0.0, 0.05)
        assert (box.left, box.right, box.bottom, box.top) == ("free", "free", "periodic", "periodic")
        assert [(r.x0, r.x1, r.material, r.rho, r.vx, r.P) for r in c2.regions] == \
            [(r.x0, r.x1, r.material, r.rho, r.v, r.P) for r in c1.regions]
        assert all((r.y0, r.y1, r.vy) == (0.0, 0.05, 0.0) for r in c2.regions)
        assert c2.materials == c1.materials and c2.t_end == c1.t_end and c2.spacing == c1.spacing
        assert c2.blip_interface == c1.blip_interface
    # 20 rows at the paper's 1D spacing 1/400
    assert round(0.05 / cases.get("test1-2d").spacing) == 20
    # units: test3's system carries over
    assert cases.get("test3-2d").units == "cm-g-us" and cases.get("test1-2d").units == "dimensionless"


def test_noh_and_impact_follow_their_definition():
    noh = cases.get("noh-2d")
    (disc,) = noh.regions
    assert (disc.shape, disc.cx, disc.cy, disc.r) == ("disc", 0.0, 0.0, 1.0)
    assert (disc.rho, disc.P, disc.v_radial) == (1.0, 1e-6, -1.0)
    assert noh.material("gas").param("gamma") == pytest.approx(5.0 / 3.0, rel=1e-15)
    assert (noh.spacing, noh.t_end, noh.window.kind, noh.window.r_max) == (0.01, 0.6, "noh", 0.35)
    imp = cases.get("impact-2d")
    geom = [(r.x0, r.x1, r.y0, r.y1, r.material, r.vx) for r in imp.regions]
    assert geom == [(0.0, 0.6, -0.6, 0.6, "aluminium", 0.5328), (0.6, 0.8, -1.2, 1.2, "aluminium", 0.0),
                    (0.8, 1.2, -1.2, 1.2, "light", 0.0), (1.2, 1.4, -1.2, 1.2, "aluminium", 0.0)]
    assert imp.boundaries == ("free",) * 4
    assert (imp.spacing, imp.t_end, imp.window.kind, imp.window.band) == (1 / 200, 0.3, "axis", 0.05)
    assert imp.materials == cases.get("test3").materials and imp.units == "cm-g-us"


def test_test1_2d_takes_the_mach_ratio_like_test1():
    run = cases.make_run("test1-2d", mach_ratio=0.5)
    assert run.case.material("middle").param("Ma") == 0.5
    assert run.case.material("outer").param("Ma") == 1.0
    assert run.t_end == 0.3  # the paper's Fig. 3 end time, as for test1
    assert cases.make_run("test1-2d").t_end == 0.4
    assert cases.make_run("test1-2d").run_id == cases.make_run("test1-2d", mach_ratio=2.0).run_id


def test_user_case_defaults_and_round_trip():
    case = case_from_dict("small", _small())
    rect = case.regions[0]
    assert (rect.y0, rect.y1) == (0.0, 0.1)  # the width fills in y0, y1
    assert case.boundaries == ("free", "free", "periodic", "periodic")  # missing sides are free
    assert Case2D.from_dict("small", case.to_dict()) == case
    # cases.get finds a 2D case in a study's cases: mapping by its dimension
    assert isinstance(cases.get("small", {"small": _small()}), Case2D)


def test_one_dimensional_cases_refuse_the_cvt_layouts():
    with pytest.raises(ConfigError, match="allowed: equal-mass, equal-spacing$"):
        cases.make_run("test1", layout="cvt-equal-mass")
    assert cases.make_run("noh-2d", layout="cvt-equal-volume").numerics.layout == "cvt-equal-volume"
    assert isinstance(cases.get("test1"), Case)


def _broken(path, value):
    d = copy.deepcopy(_small())
    target = d
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


@pytest.mark.parametrize(
    "path, value, fragment",
    [
        (("bogus",), 1, "cases.small.bogus: unknown key"),
        (("dimension",), 3, "cases.small.dimension: got 3; allowed: 2"),
        (("regions", 0, "shape"), "triangle", "regions[0].shape: got 'triangle'; allowed: rect, disc"),
        (("regions", 2, "r"), KeyError, "regions[2].r: missing"),
        (("regions", 2, "r"), -1.0, "regions[2].r: got -1.0"),
        (("regions", 0, "x1"), -1.0, "regions[0]: need x1 > x0"),
        (("regions", 0, "v_radial"), -1.0, "regions[0].v_radial: unknown key"),
        (("regions", 0, "e"), 2.0, "regions[0]: give P or e, not both"),
        (("regions", 1, "P"), KeyError, "regions[1]: give P or e for the ideal material 'gas'"),
        (("regions", 1, "material"), "steel", "regions[1].material: got 'steel'; allowed: gas"),
        (("regions", 2, "cy"), 0.095, "regions[2]: y from 0.075 to 0.115 leaves the box"),
        (("boundaries", "top"), "free", "boundaries: bottom and top must both be periodic or neither"),
        (("boundaries", "left"), "open", "boundaries.left: got 'open'; allowed: free, periodic, wall"),
        (("window", "kind"), "sphere", "window.kind: got 'sphere'; allowed: planar, noh, axis"),
        (("window",), {"kind": "noh"}, "window.r_max: missing"),
        (("window",), {"kind": "axis", "band": 0.1, "x": [0, 1]}, "window.x: unknown key"),
        (("units",), "SI", "units: got 'SI'; allowed: dimensionless, cm-g-us"),
        (("width",), 0.0, "width: got 0.0"),
        (("spacing",), KeyError, "spacing: missing"),
    ],
)
def test_bad_input_is_a_one_line_error_naming_key_and_allowed(path, value, fragment):
    with pytest.raises(ConfigError) as info:
        case_from_dict("small", _broken(path, value))
    msg = str(info.value)
    assert fragment in msg
    assert "\n" not in msg


def test_a_barotropic_pressure_must_follow_from_rho():
    d = copy.deepcopy(BUILTIN["test1-2d"])
    d["regions"][0]["P"] = 0.5  # rho = rho0 = 1: the barotropic pressure is 0
    with pytest.raises(ConfigError, match=r"regions\[0\].P: barotropic pressure follows from rho"):
        case_from_dict("t", d)
