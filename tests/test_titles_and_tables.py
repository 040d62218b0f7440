"""Figure titles name the run once; report tables show a numerical zero as 0."""

from __future__ import annotations

import pytest

from hydroarm.sim.result import Result, run_label
from hydroarm.viz.report import ZERO_ATOL, ZERO_RTOL, format_number
from hydroarm.viz.sim_plots import tracking_error_figure
from test_result import make_result


def _result(model_name: str, scenario_name: str) -> Result:
    return make_result(T=5, model_name=model_name, scenario_name=scenario_name)


def test_run_label_names_a_shared_name_once():
    assert run_label("seed", "seed") == "seed"
    assert run_label("seed", "") == "seed"
    assert run_label("", "grip") == "grip"
    assert run_label("", "") == ""


def test_run_label_names_the_scenario_and_then_a_different_model():
    assert run_label("seed", "adams") == "adams (model seed)"


@pytest.mark.parametrize(
    ("model", "scenario", "title"),
    [
        ("seed", "seed", "seed: Tracking error q − q_ref"),
        ("seed", "adams", "adams (model seed): Tracking error q − q_ref"),
        ("", "", "Tracking error q − q_ref"),
    ],
)
def test_figure_titles(model, scenario, title):
    r = _result(model, scenario)
    fig = tracking_error_figure(r)
    assert fig._suptitle.get_text() == f"{title}\n{r.meta['environment']}"  # the environment
    assert "·" not in fig._suptitle.get_text()
    bare = make_result(T=5, model_name=model, scenario_name=scenario, meta={})
    assert tracking_error_figure(bare)._suptitle.get_text() == title  # none recorded


def test_format_number_shows_a_numerical_zero_as_0():
    assert format_number(2.96e-31, column_max=11.86) == "0"
    assert format_number(-3e-14, column_max=11.86) == "0"  # below 1e-12 of the column
    assert format_number(-0.0) == "0"
    assert format_number(0.0, column_max=0.0) == "0"
    assert format_number(1e-16) == "0"  # the absolute floor, alone in its column
    assert ZERO_ATOL == 1e-15 and ZERO_RTOL == 1e-12


def test_format_number_keeps_small_but_real_numbers():
    assert format_number(11.857634) == "11.858"
    assert format_number(0.0600123, column_max=11.86) == "0.060012"
    assert format_number(6.3e-4, column_max=2.0) == "0.00063"  # an inertia beside a mass
    assert format_number(2e-11, column_max=11.86) == "2e-11"  # above 1e-12 of the column
    assert format_number(3e-15) == "3e-15"  # above the floor, alone in its column
    assert format_number(float("nan")) == "—"
    assert format_number(float("inf"), column_max=1.0) == "—"


def test_report_table_zeroes_against_its_column():
    import re

    from hydroarm.viz.report import _num, _table

    def cell(value, column):
        return _num(value, "torque_effects.csv", column, "max_abs")

    rows = [
        ["gravity", cell(2.96e-31, "j1"), cell(2.96e-31, "j2")],
        ["inertia", cell(11.857634, "j1"), cell(3e-14, "j2")],
    ]
    html = _table(["effect", "joint 1 [N·m]", "joint 2 [N·m]"], rows)
    shown = re.findall(r'<td class="num" [^>]*>([^<]*)</td>', html)
    # joint 1: round-off beside 11.86 N·m reads 0; joint 2: 2.96e-31 is below the floor, and
    # 3e-14, the largest of its column, is that column's scale and stays
    assert shown == ["0", "0", "11.858", "3e-14"]
    assert html.count('data-value="2.96e-31"') == 2  # the exact value stays for checking
