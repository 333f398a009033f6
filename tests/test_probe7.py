"""The seventh outside probe's findings, each refused in one line: a work object whose oframe sinks
every target into the board, without a plan to compare it with."""

import pytest

from rapid_edits import report_on
from test_probe5_rapid import IDENTITY_OFRAME, edited, issues


@pytest.mark.parametrize("options", [{}, {"board_thickness_mm": 40.0}], ids=["the Board line", "the thickness given"])
def test_an_oframe_that_sinks_the_targets_into_the_board_is_below_its_floor(options, tmp_path):
    report = report_on(edited(IDENTITY_OFRAME, "[[0, 0, -100], [1, 0, 0, 0]]];"), tmp_path, **options)
    floor = [message for check, message in issues(report) if check == "floor"]
    assert floor, issues(report)
    assert "mm in the work object's user frame, the board's (z " in floor[0]
    assert "mm in its object frame, moved by its oframe), below -38 mm" in floor[0]


def test_an_identity_oframe_holds_the_targets_where_they_are(tmp_path):
    assert not [i for i in issues(report_on(edited(IDENTITY_OFRAME, IDENTITY_OFRAME), tmp_path)) if i[0] == "floor"]


def test_a_cut_id_longer_than_a_name_is_refused():
    from planner.errors import PlannerError
    from planner.plan import Plan
    from test_plan_contract_checks import PLAN, changed

    with pytest.raises(PlannerError, match=r"^id of cut 0 of the plan is 101 characters long \('aaa.*\); a cut id is "
                                           r"a name of at most 100 characters$"):
        Plan.from_dict(changed(lambda p: p["cuts"][0].update(id="a" * 101)))
    assert Plan.from_dict(changed(lambda p: p["cuts"][0].update(id="a" * 100))).n_frames == 4


def test_a_npy_with_bytes_after_its_array_or_short_of_it_is_refused(tmp_path):
    import numpy as np

    from targets.errors import TargetError
    from targets.io import load_target

    path = tmp_path / "t.npy"
    np.save(path, np.ones((3, 4)))
    path.write_bytes(path.read_bytes() + b"\0" * 10)
    with pytest.raises(TargetError, match=r"header gives shape \(3, 4\) of float64 \(96 bytes of data\) but holds 106 "
                                          r"bytes after it"):
        load_target(path, pixel_mm=1.0)


def test_numbers_padded_with_spaces_are_not_read_as_numbers(tmp_path):
    from nets.dataset import load_dataset
    from nets.errors import DatasetError
    from test_dataset import small_columns, write_csv

    path = write_csv(tmp_path / "runs.csv", small_columns(), {(1, "feed_mm_s"): " 12 "})
    with pytest.raises(DatasetError, match=r"feed_mm_s in row 1 \(line 2 of .*\) is ' 12 '; it must be a number"):
        load_dataset(path)


@pytest.mark.parametrize("padded, k", [(" force_n", 7), ("force_n ", 7), ("material_removal\t", 15)])
def test_a_header_cell_padded_with_spaces_is_refused_naming_the_column_and_its_text(tmp_path, padded, k):
    """Probe 8: a header cell ' force_n' was read as force_n, though a value ' 12 ' is refused."""
    from nets.dataset import load_dataset
    from nets.dataset_rules import CONTRACT_COLUMNS
    from nets.errors import DatasetError
    from test_dataset import small_columns, write_csv

    columns = {(padded if name == padded.strip() else name): values for name, values in small_columns().items()}
    path = write_csv(tmp_path / "runs.csv", columns)
    assert list(columns).index(padded) + 1 == k and CONTRACT_COLUMNS[k - 1] == padded.strip()
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value) == (f"the header of {path} names column {k} {padded!r}, with space around the name; a "
                                  f"column's name is written without it: {padded.strip()!r}")


@pytest.mark.parametrize("written", ["9007199254740993", "9007199254740999"])
def test_a_frame_past_2_to_the_53_is_refused_by_that_bound_as_written(tmp_path, written):
    """Probe 8: frame 2**53 + 1 read as the float 2**53, within the bound, and was refused as an s_mm
    ordering fault naming frame 9007199254740992."""
    from nets.dataset import load_dataset
    from nets.errors import DatasetError
    from test_dataset import small_columns, write_csv

    path = write_csv(tmp_path / "runs.csv", small_columns(), {(1, "frame"): written})
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value) == (f"frame in row 1 (line 2 of {path}) is {written}; it must be a non-negative "
                                  "integer <= 9007199254740992")


@pytest.mark.parametrize("column, twin", [("cut_id", "ce\u0301"), ("session", "robo\u0301t")])
def test_texts_equal_under_nfc_but_spelled_apart_are_refused_showing_both(tmp_path, column, twin):
    """Probe 8: cut ids 'c\\xe9' (NFC) and 'ce\\u0301' (NFD) were read as two cuts without a word."""
    import unicodedata

    from nets.dataset import load_dataset
    from nets.errors import DatasetError
    from test_dataset import small_columns, write_csv

    columns = small_columns()
    composed = unicodedata.normalize("NFC", twin)
    path = write_csv(tmp_path / "runs.csv", columns, {(1, column): composed, (2, column): twin})
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value) == (f"{column} in rows 1 and 2 (lines 2 and 3 of {path}) is {ascii(composed)} and "
                                  f"{ascii(twin)}: one text under Unicode NFC normalisation spelled with different "
                                  "code points, which would be counted apart; write it one way")
