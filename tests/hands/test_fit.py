"""A hand's opening and tip step from its model, and objects judged against them."""

import numpy as np
import pytest
import trimesh

from grasplab.geometry import ObjectModel, builtin_object, mass_properties
from grasplab.hands import barrett_hand, parallel_jaw
from grasplab.hands.fit import FIT_VERDICTS, hand_size, object_fit


def _box_object(size, name="box") -> ObjectModel:
    mesh = trimesh.creation.box(size)
    com, inertia, _ = mass_properties(mesh, 0.2)
    return ObjectModel(name=name, vertices=np.asarray(mesh.vertices), faces=np.asarray(mesh.faces),
                       parts=(np.asarray(mesh.vertices),), mass=0.2, com=com, inertia=inertia)


def test_barrett_opening_is_f1_to_f2_at_ninety_degrees_spread():
    h = barrett_hand()
    size = hand_size(h)
    # At 90 deg spread F1 and F2 face each other 2 (spread offset + knuckle offset) apart;
    # the gap is between their distal capsules (radius 0.9 link radius).
    assert size.opening == pytest.approx(2 * (h.spread_offset + h.knuckle_offset) - 2 * 0.9 * h.link_radius, abs=1e-6)


def test_barrett_tip_step_sums_the_coupled_joints_along_the_straight_finger():
    h = barrett_hand()
    size = hand_size(h, timestep=0.004)
    tip = h.proximal_length + h.distal_length + 0.9 * h.link_radius  # farthest point from the proximal axis
    distal = h.distal_length + 0.9 * h.link_radius  # ... and from the distal axis
    expected = 0.004 * (h.closing_speed * tip + h.coupling * h.closing_speed * distal)
    assert size.tip_step == pytest.approx(expected, rel=1e-9)
    assert size.min_thickness == pytest.approx(2 * expected)
    assert hand_size(h, timestep=0.002).tip_step == pytest.approx(expected / 2)


def test_parallel_jaw_opening_and_step():
    h = parallel_jaw()
    size = hand_size(h)
    assert size.opening == pytest.approx(h.max_opening, abs=1e-9)
    assert size.tip_step == pytest.approx(h.closing_speed * size.timestep)


def test_objects_too_large_too_thin_and_fitting():
    barrett = barrett_hand()
    big = object_fit(_box_object((0.2, 0.2, 0.2), "crate"), barrett)
    assert big.verdict == "too large" and "crate" in big.message and "130.2 mm" in big.message
    thin = object_fit(_box_object((0.1, 0.1, 0.002), "foil"), barrett)
    assert thin.verdict == "too thin" and thin.thinnest == pytest.approx(0.002)
    assert "--units" in thin.message
    cd = object_fit(builtin_object("cd_case"), barrett)
    assert cd.verdict == "fits" and cd.thinnest == pytest.approx(0.0104, abs=1e-6)
    # the Barrett hand takes a 100 mm box, the 80 mm parallel jaw does not
    assert object_fit(_box_object((0.1, 0.1, 0.1)), barrett).verdict == "fits"
    assert object_fit(_box_object((0.1, 0.1, 0.1)), parallel_jaw()).verdict == "too large"
    assert {big.verdict, thin.verdict, cd.verdict} == set(FIT_VERDICTS)


def test_a_wide_object_with_a_thin_piece_fits_and_says_so():
    """The built-in pitcher is wider than the Barrett opening nowhere, its handle thinner than
    the whole: the message names the thinnest piece only when the whole is wider."""
    fit = object_fit(builtin_object("pitcher"), barrett_hand())
    assert fit.verdict == "fits"
    assert fit.thinnest_part < fit.thinnest
    assert fit.height == pytest.approx(0.254, abs=1e-3)
    wide = _box_object((0.15, 0.15, 0.15))
    two = ObjectModel(name="two", vertices=wide.vertices, faces=wide.faces,
                      parts=(np.asarray(wide.vertices) * [1, 1, 0.1],), mass=0.2, com=wide.com, inertia=wide.inertia)
    fit = object_fit(two, barrett_hand())
    assert fit.verdict == "fits" and "thinnest piece is 15.0 mm" in fit.message
