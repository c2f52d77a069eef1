"""The contract's checks (ddarm_idic/contract/parameters.py): a valid value gives None, every
invalid one a reason that says what was expected (the text a rejected set or a start-up error
shows); a Spec takes its ROS type from its default, or refuses a range it cannot carry."""

import math

import pytest

from ddarm_idic.contract import parameters as C


def test_scalar_checks():
    assert C.finite(1.5) is None and C.finite(3) is None
    for bad in (math.nan, math.inf, True, "1.0"):
        assert "finite number" in C.finite(bad)
    assert C.positive(1e-9) is None and "> 0" in C.positive(0.0)
    assert C.non_negative(0.0) is None and ">= 0" in C.non_negative(-1e-9)
    assert C.not_empty("base_link") is None and C.not_empty("") == "must not be empty"
    closed, open_low = C.in_range(0.0, 1.0), C.in_range(0.0, 1.0, low_open=True)
    assert closed(0.0) is None and closed(1.0) is None and "[0.0, 1.0]" in closed(1.5)
    assert "(0.0, 1.0]" in open_low(0.0) and open_low(1e-12) is None
    assert "[0.0, 1.0)" in C.in_range(0.0, 1.0, high_open=True)(1.0)
    assert C.integer_in(1, 10)(10) is None
    for bad in (0, 11, 2.0, True):
        assert "integer in [1, 10]" in C.integer_in(1, 10)(bad)
    assert C.one_of(("a", "b"))("b") is None
    assert C.one_of(("a", "b"))("c") == "must be one of ['a', 'b'], got 'c'"


def test_list_checks():
    three = C.length(3, C.finite)
    assert three([0.0, 1.0, 2.0]) is None
    assert three([0.0]) == "must have 3 elements, got 1"
    assert three([0.0, math.nan, 1.0]).startswith("element 1: must be a finite number")
    assert C.empty_or(three)([]) is None and C.empty_or(three)([1.0]) is not None
    assert C.all_of(C.finite, C.positive)(-1.0) == "must be > 0, got -1.0"
    assert C.unit_quaternion([0.0, 0.0, 0.0, 1.0]) is None
    assert "unit quaternion" in C.unit_quaternion([1.0, 1.0, 0.0, 0.0])
    assert C.unit_quaternion([1e308, 1e308, 0.0, 0.0]) is not None  # no overflow to a pass
    assert C.direction(1000.0)([0.0, 0.0, 2.0]) is None
    assert C.direction(1000.0)([0.0, 0.0, 0.0]) == "must not be the zero vector"
    assert "[-1000.0, 1000.0]" in C.direction(1000.0)([0.0, 0.0, 1e4])
    limits = C.per_joint(["a", "b"], upper=[2.0, 1.0])
    assert limits([2.0, 1.0]) is None and "exceeds" in limits([2.0, 1.5])
    assert "> 0" in limits([0.0, 1.0]) and "2 values" in limits([1.0])
    assert C.finite_list(2, 10.0)([1.0, -10.0]) is None
    assert "+-10" in C.finite_list(2, 10.0)([1.0, 11.0])


def test_a_spec_has_a_ros_type():
    assert C.Spec("a", 1.0, "").type == "double" and C.Spec("b", [1], "").type == "integer_array"
    assert C.Spec("c", [], "", type="string_array").type == "string_array"
    with pytest.raises(ValueError):
        C.Spec("d", [], "")  # an empty list says nothing about its type
    with pytest.raises(ValueError):
        C.Spec("e", "x", "", range=(0.0, 1.0))  # a string has no range
