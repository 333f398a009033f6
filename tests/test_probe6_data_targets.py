"""The sixth outside probe's datasets and targets: what was read without a word, or refused in the wrong
words, is refused in one line naming the value, where it is and the rule, and nothing is written."""

import numpy as np
import pytest

from nets.dataset import CutDataset, load_dataset
from nets.errors import DatasetError
from test_dataset import small_columns, write_csv


# --- datasets -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("changes, reason", [
    # one row's place lost among the cut's others: not the "place not known" of a whole cut
    ({(2, "x_mm"): "nan"}, "x_mm in row 2 (line 3 of {src}) is nan, but cut 'c0' gives it on other rows ("),
    ({(2, "heading_deg"): "inf"}, "heading_deg in row 2 (line 3 of {src}) is inf; it must be a finite number (deg)"),
    ({(7, "heading_deg"): "nan"}, "heading_deg in row 7 (line 8 of {src}) is nan, but cut 'c1' gives it on other "
                                  "rows ("),
    ({(1, "time_s"): "-inf"}, "time_s in row 1 (line 2 of {src}) is -inf; it must be a finite number (s)"),
    ({(1, "board"): "inf", (2, "board"): "inf", (3, "board"): "inf", (4, "board"): "inf"},
     "board in row 1 (line 2 of {src}) is inf; it must be a finite number"),
])
def test_a_lost_or_infinite_number_in_a_meant_extra_is_refused(tmp_path, changes, reason):
    columns = {**small_columns(), "heading_deg": [10.0] * 12, "time_s": np.arange(12.0), "board": [0.0] * 12}
    path = write_csv(tmp_path / "runs.csv", columns, changes)
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert reason.format(src=path) in str(refused.value)
    assert "\n" not in str(refused.value)


def test_a_cut_without_a_meant_extra_is_still_read_as_nan(tmp_path):
    # as CutDataset.concat writes it: the cut of a dataset that had no heading_deg holds nan on every row
    columns = {**small_columns(), "heading_deg": [np.nan] * 4 + [10.0] * 8}
    assert load_dataset(write_csv(tmp_path / "runs.csv", columns)).n_cuts == 3
    one, other = small_columns(), {**small_columns(1), "heading_deg": [5.0] * 12}
    other["cut_id"] = [f"d{k}" for k in range(3) for _ in range(4)]
    both = CutDataset.concat([CutDataset(one), CutDataset(other)])
    assert np.isnan(both["heading_deg"][:12]).all()


def test_a_header_column_without_a_name_is_refused(tmp_path):
    path = tmp_path / "runs.csv"
    write_csv(path, small_columns())
    path.write_text("".join(line.rstrip("\r\n") + ",\n" for line in path.read_text().splitlines(keepends=True)))
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value).startswith(f"the header of {path} has no name for column 18 of 18 (its last)")


def test_a_frame_of_400_digits_is_shown_as_written_and_held_to_the_bound(tmp_path):
    path = write_csv(tmp_path / "runs.csv", small_columns(), {(1, "frame"): "9" * 400})
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    message = str(refused.value)
    assert "is inf" not in message
    assert message.startswith(f"frame in row 1 (line 2 of {path}) is '999999999999'...'9999' (400 characters) (past "
                              "the largest double")
    assert message.endswith("it must be a non-negative integer <= 9007199254740992")
