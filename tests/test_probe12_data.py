"""The twelfth outside probe's datasets: a header of a hundred thousand columns read in quadratic time, a carved
length a thousand times its cut's, and time_s running backwards along a cut, each refused in one line naming what,
where, the value and the limit."""

import time

import numpy as np
import pytest

import nets.dataset_header
from nets.dataset import load_dataset
from nets.dataset_header import check_header
from nets.dataset_rules import CONTRACT_COLUMNS, MAX_COLUMNS
from nets.errors import DatasetError
from test_dataset import small_columns, write_csv


def test_a_header_past_the_column_limit_is_refused_before_its_rows_are_read(tmp_path):
    path = tmp_path / "wide.csv"
    header = list(CONTRACT_COLUMNS) + [f"x{k}" for k in range(MAX_COLUMNS)]
    # a row that breaks contract 1 at once: the refusal is the header's, so no row was read
    path.write_text(",".join(header) + "\n" + ",".join(["?"] * len(header)) + "\n", encoding="utf-8")
    with pytest.raises(DatasetError, match=rf"^the header of {path} names {len(header)} columns; a cut dataset may "
                                           rf"have at most {MAX_COLUMNS} \(contract 1's 15 and the extras"):
        load_dataset(path)


def test_a_dataset_at_the_column_limit_loads():
    columns = small_columns()
    columns.update({f"x{k}": [float(k)] * 12 for k in range(MAX_COLUMNS - len(columns))})
    assert len(nets.dataset.CutDataset(columns).column_names) == MAX_COLUMNS
    columns["one_too_many"] = [0.0] * 12
    with pytest.raises(DatasetError, match=rf"has {MAX_COLUMNS + 1} columns; a cut dataset may have at most "):
        nets.dataset.CutDataset(columns)


def test_the_header_rules_take_time_linear_in_the_columns(monkeypatch):
    # list.count for every name took 6 s for 20,000 columns and 150 s for 100,000; counted once, 50,000 take ms
    monkeypatch.setattr(nets.dataset_header, "MAX_COLUMNS", 10**6)
    header = list(CONTRACT_COLUMNS) + [f"x{k}" for k in range(50_000)]
    start = time.perf_counter()
    check_header(header, "wide.csv")
    with pytest.raises(DatasetError, match="names column 'x49999' more than once"):
        check_header(header + ["x49999"], "wide.csv")
    assert time.perf_counter() - start < 5.0


def test_a_carved_length_past_the_command_and_the_board_is_refused(tmp_path):
    # probe 12: length_mm 1000 times (m read as mm) its commanded 54 mm, without and with the board's size
    path = write_csv(tmp_path / "long.csv", small_columns(), {(row, "length_mm"): "79000" for row in range(1, 5)})
    with pytest.raises(DatasetError, match=(
            rf"^length_mm of cut 'c0' in row 1 \(line 2 of {path}\) is 79000.0, longer than a cut commanded 80.0 mm long "
            r"can carve: it must be <= 7151.07 mm, the target_length_mm plus the diagonal of the longest board \(5000 x "
            r"5000 mm\), as far as a split ahead of the edge can run \(a length in metres or another unit\?\) "
            r"\(3 more rows")):
        load_dataset(path)
    columns = small_columns()
    columns.update(board_length_mm=[300.0] * 12, board_width_mm=[200.0] * 12)
    path = write_csv(tmp_path / "board.csv", columns, {(row, "length_mm"): "441" for row in range(5, 9)})
    with pytest.raises(DatasetError, match=r"length_mm of cut 'c1' in row 5 .* is 441.0, .* it must be <= 420.555 mm, "
                                           r"the target_length_mm plus the diagonal of its board \(300 x 200 mm\)"):
        load_dataset(path)
    load_dataset(write_csv(tmp_path / "ok.csv", columns, {(row, "length_mm"): "420" for row in range(5, 9)}))


def test_time_s_running_backwards_along_a_cut_is_refused(tmp_path):
    columns = small_columns()
    columns["time_s"] = list(10.0 - 0.01 * np.arange(12))
    path = write_csv(tmp_path / "back.csv", columns)
    with pytest.raises(DatasetError, match=(
            rf"^time_s of cut 'c0' runs backwards: frame 1 \(row 2\) is at 9.99 s, before frame 0 \(row 1\) at 10.0 s "
            rf"\(lines 2 and 3 of {path}\); a cut's frames are carved in the order of frame, so time_s must not "
            r"decrease along a cut \(8 more rows")):
        load_dataset(path)
    # forwards, equal (fewer digits printed) and nan on a whole cut are read; cuts need not follow each other in time
    columns["time_s"] = [5.0, 5.1, 5.1, 5.2] + [1.0, 1.1, 1.2, 1.3] + [np.nan] * 4
    assert np.isnan(load_dataset(write_csv(tmp_path / "ok.csv", columns))["time_s"][-1])
