"""The conclusions the paper-figure captions state (pipeline/figures/captions.py), on numbers
chosen by hand on either side of each threshold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.figures import captions as c

NAN = math.nan


def test_blip_factor_and_its_sentence():
    assert c.blip_factor(0.027, 0.54) == pytest.approx(20.0, rel=1e-12)  # 0.54 / 0.027
    assert c.blip_factor(0.044, 0.0005) == pytest.approx(0.0005 / 0.044, rel=1e-12)
    for bad in ((0.0, 0.5), (NAN, 0.5), (0.1, NAN), (-0.1, 0.5)):
        assert math.isnan(c.blip_factor(*bad))
    assert c.flux_effect_text(0.027, 0.54).startswith("the mass flux lowers the interface blip 20-fold")
    assert "RAISES the interface blip 88-fold" in c.flux_effect_text(0.044, 0.0005)  # 0.044 / 0.0005
    assert c.flux_effect_text(NAN, 0.5) == "the blip comparison is not available"


def test_orders_from_halving_and_refinement():
    # a first-order drift halves with dt, a second-order one quarters
    assert c.order_from_ratio(2.6e-3, 1.3e-3, 2.0) == pytest.approx(1.0, rel=1e-12)
    assert c.order_from_ratio(2.4e-6, 0.6e-6, 2.0) == pytest.approx(2.0, rel=1e-12)
    # a loss that falls by 4**0.25 = sqrt(2) from refine 1 to 4 is of order 1/4 in N
    assert c.order_from_ratio(1.0, 1.0 / math.sqrt(2.0), 4.0) == pytest.approx(0.25, rel=1e-12)
    for bad in ((0.0, 1.0), (1.0, 0.0), (NAN, 1.0), (1.0, -1.0)):
        assert math.isnan(c.order_from_ratio(*bad, 2.0))


def test_onset_is_the_first_time_above_the_threshold():
    t = np.array([0.0, 0.1, 0.156, 0.2])
    rel = np.array([0.0, 3e-15, -2e-6, 4e-3])
    assert c.onset_time(t, rel) == 0.156  # |-2e-6| > 1e-6 first at the third point
    assert math.isnan(c.onset_time(t, np.array([0.0, 1e-15, 1e-7, 9e-7])))


def test_order_of_magnitude_of_the_papers_claim():
    ref = c.PAPER_TRAD_MOMENTUM  # 2e-3
    assert c.within_order_of_magnitude(6.6e-3, 1.9e-2, ref)   # 3.3 and 9.5 times it
    assert not c.within_order_of_magnitude(6.6e-3, 2.1e-2, ref)  # 10.5 times
    assert not c.within_order_of_magnitude(1.9e-4, 1e-3, ref)    # 0.095 times
    assert not c.within_order_of_magnitude(NAN, NAN, ref)


def test_fig6_conservation_verdicts():
    v = c.conservation(6e-15, 2.6e-3, 2.4e-6)
    assert v.momentum_round_off and not v.energy_within_paper and not v.kdk_close  # 2.4e-6 > 1e-6
    v = c.conservation(6e-15, 2.6e-3, 5e-7)
    assert v.kdk_close
    v = c.conservation(1e-9, 5e-8)
    assert not v.momentum_round_off and v.energy_within_paper and v.kdk_close is None
    assert c.conservation(NAN, 1e-3) is None and c.conservation_text(NAN, 1e-3) == ""
    text = c.conservation_text(6e-15, 2.6e-3, 5e-7, 2.01)
    assert text.startswith("Momentum is conserved to round-off") and "NOT within the paper's 1e-7" in text
    assert "divides the drift by 2.01" in text and "close to the paper's figure" in text
    assert c.conservation_text(1e-9, 5e-8) == ("Momentum varies by 1e-09, above round-off. "
                                               "Energy varies by 5e-08, within the paper's 1e-7.")


def test_traditional_momentum_verdicts():
    assert c.antisymmetric_conserves(6e-15) and not c.antisymmetric_conserves(2e-3)
    assert not c.antisymmetric_conserves(NAN)
    assert c.signed_equals_absolute(3e-15, 4e-15) and not c.signed_equals_absolute(3e-15, 1e-3)
    assert not c.signed_equals_absolute(NAN, 0.0)


def test_convergence_verdicts():
    assert c.convergence([(NAN, 0.5)]) is None and c.convergence_text([]) == ""
    v = c.convergence([(0.84, 0.6), (0.94, 1.0), (1.05, 0.9), (NAN, 0.2)])
    assert (v.lowest, v.highest, v.above_first_order, v.density_slower, v.settings) == (0.84, 1.05, False, 2, 3)
    assert c.convergence([(1.06, 1.1)]).above_first_order  # past the 1.05 slack
    text = c.convergence_text([(0.84, 0.6), (0.94, 1.0)])
    assert text == (" The pressure orders lie in [0.84, 0.94] (none above first order); density converges more "
                    "slowly than pressure in 1 of 2 settings (consistent with contacts, which carry density but "
                    "no pressure jumps, staying more smeared than shocks).")


def test_number_format_and_comparison():
    assert c.g(0.0012345) == "0.00123" and c.g(NAN) == "n/a" and c.g(None) == "n/a"
    assert c.first_is_lower(0.0005, 0.26) and not c.first_is_lower(0.26, 0.0005)
    assert not c.first_is_lower(NAN, 0.26) and not c.first_is_lower(0.1, NAN)
