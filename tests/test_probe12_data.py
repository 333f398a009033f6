"""The twelfth outside probe's datasets: a header of a hundred thousand columns read in quadratic time, refused in one
line naming what, where, the value and the limit."""

import time

import pytest

import nets.dataset_header
from nets.dataset import load_dataset
from nets.dataset_header import check_header
from nets.dataset_rules import CONTRACT_COLUMNS, MAX_COLUMNS
from nets.errors import DatasetError
from test_dataset import small_columns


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
