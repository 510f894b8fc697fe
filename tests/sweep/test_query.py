"""``--where`` conditions: read by ``ast`` without eval, empty cells false, best first."""

from __future__ import annotations

import pytest

from linkage_cli.mechanism.errors import UsageError
from linkage_cli.sweep.query import Condition

COLUMNS = ["variant", "loops[0].links[1].length", "assembles", "crank.full", "rocker.span"]


def _row(n, length, full, span):
    return {"variant": n, "loops[0].links[1].length": length, "assembles": True,
            "crank.full": full, "rocker.span": span}


ROWS = [_row(0, 3.0, True, 50.0), _row(1, 4.0, True, 70.0), _row(2, 5.0, False, 90.0),
        _row(3, 6.0, True, 65.0), _row(4, 7.0, None, None)]


@pytest.mark.parametrize("text, chosen", [
    ("rocker.span >= 60 and crank.full", [1, 3]),
    ("rocker.span < 60 or not crank.full", [0, 2]),
    ("50 < rocker.span <= 70", [1, 3]),
    ("loops[0].links[1].length * 2 > 9 and abs(rocker.span - 80) <= 15", [2, 3]),
    ("crank.full == false", [2]),
    ("not rocker.span > 0", []),
])
def test_conditions_select_the_rows_they_say_and_empty_cells_never_meet_them(text, chosen):
    assert sorted(r["variant"] for r in Condition(text, COLUMNS).select(ROWS)) == chosen


def test_the_selection_is_best_first_by_the_first_comparison():
    assert [r["variant"] for r in Condition("rocker.span > 55", COLUMNS).select(ROWS)] == [2, 1, 3]
    assert [r["variant"] for r in Condition("rocker.span < 80", COLUMNS).select(ROWS)] == [0, 3, 1]
    assert [r["variant"] for r in Condition("60 < rocker.span", COLUMNS).select(ROWS)] == [2, 1, 3]


@pytest.mark.parametrize("text, message", [
    ("rocker.spam > 1", "no column 'rocker.spam': did you mean 'rocker.span'?"),
    ("__import__('os').system('true')", "is not allowed"),
    ("rocker.span.real > 1", "no column"),
    ("[x for x in ()]", "is not allowed"),
    ("rocker.span >", "not a condition"),
])
def test_anything_else_is_a_usage_error_naming_it(text, message):
    with pytest.raises(UsageError, match=message.replace("(", r"\(").replace(")", r"\)")
                       .replace("[", r"\[").replace("?", r"\?")):
        Condition(text, COLUMNS)
