"""Contract 1, the cut dataset: round trips, every refusal, concat, grouped splits, summary.

The hand-built dataset has 3 cuts of 4 frames. Its labels were chosen so that each rate has a
different value, worked out by hand below (``test_summary_counts_and_rates``).
"""

import csv
import errno
import hashlib

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from sklearn.dummy import DummyRegressor
from sklearn.model_selection import GroupKFold, cross_validate

import nets.dataset
from nets.dataset import (CONTRACT_COLUMNS, CutDataset, cut_groups, grouped_kfold, load_dataset,
                          save_dataset)
from nets.errors import DatasetError, NetsError
from robot_model.errors import CarvingError
from robot_model.tolerances import TOLERANCES

# cut c0 (human): removes material on 3 frames, never damages: a successful cut
# cut c1 (human): removes material on every frame, stalls on its last frame: a failed cut
# cut c2 (robot): removes nothing, damages nothing: a failed cut
TOOL_DAMAGING = [0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0]
MATERIAL_REMOVAL = [1, 1, 1, 0, 1, 1, 1, 1, 0, 0, 0, 0]


def small_columns(seed=0):
    """3 cuts x 4 frames, two sessions, an extra text and an extra numeric column."""
    rng = np.random.default_rng(seed)
    n = 12
    return {
        "cut_id": ["c0"] * 4 + ["c1"] * 4 + ["c2"] * 4,
        "frame": [0, 1, 2, 3] * 3,
        "session": ["human"] * 8 + ["robot"] * 4,
        "s_mm": [0.0, 2.5, 5.0, 7.5] * 3,
        "tool_angle_deg": [10.0, 20.0, 30.0, 40.0] * 3,
        "grain_angle_deg": [0.0, 90.0, 180.0, 45.0] * 3,
        "force_n": rng.uniform(0.0, 40.0, n),  # full-precision floats for the round trips
        "feed_mm_s": [5.0, 10.0, 1 / 3, 12.5] * 3,
        "target_depth_mm": [2.0] * n,
        "target_length_mm": [80.0] * 4 + [60.0] * 4 + [40.0] * 4,
        "depth_mm": rng.uniform(0.0, 3.0, n) * np.array(MATERIAL_REMOVAL),  # a frame that removes nothing: 0 deep
        "width_mm": rng.uniform(0.0, 15.0, n),
        "length_mm": [79.0] * 4 + [58.0] * 4 + [40.5] * 4,
        "tool_damaging": TOOL_DAMAGING,
        "material_removal": MATERIAL_REMOVAL,
        "species": ["lime"] * 8 + ["oak, quarter-sawn"] * 4,
        "x_mm": rng.uniform(0.0, 300.0, n),
    }


def write_csv(path, columns, changes=None, drop=()):
    """Write columns as CSV with the csv module, not with save_dataset, so that the reader is
    tested on its own; ``changes`` maps (1-based data row, column) to the text to write."""
    names = [name for name in columns if name not in drop]
    rows = [[value if isinstance(value, str) else repr(value) for value in row]
            for row in zip(*(np.asarray(columns[name]).tolist() for name in names))]
    for (row, name), text in (changes or {}).items():
        rows[row - 1][names.index(name)] = text
    with open(path, "w", newline="", encoding="utf-8") as file:
        writer = csv.writer(file)
        writer.writerow(names)
        writer.writerows(rows)
    return path


def assert_same_columns(a, b):
    assert a.column_names == b.column_names
    for name in a.column_names:
        assert a[name].dtype == b[name].dtype, name
        assert a[name].tolist() == b[name].tolist(), name  # exact, floats included


def sha256(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def small():
    return CutDataset(small_columns())


# --- the dataset object --------------------------------------------------------------------

def test_errors_are_carving_errors():
    assert issubclass(DatasetError, NetsError) and issubclass(NetsError, CarvingError)


def test_columns_in_contract_order_then_extras_with_dtypes():
    columns = small_columns()
    scrambled = {name: columns[name] for name in reversed(list(columns))}
    ds = CutDataset(scrambled)
    assert ds.column_names == CONTRACT_COLUMNS + ("x_mm", "species")
    assert ds.extra_columns == ("x_mm", "species")
    assert ds["frame"].dtype == np.int64 and ds["tool_damaging"].dtype == np.int8
    assert ds["depth_mm"].dtype == np.float64 and ds["x_mm"].dtype == np.float64
    assert all(type(value) is str for value in ds["cut_id"]) and ds["species"][8] == "oak, quarter-sawn"
    assert len(ds) == 12 and "x_mm" in ds and "roughness" not in ds
    assert repr(ds) == "CutDataset(12 rows, 3 cuts, sessions ['human', 'robot'], from <memory>)"


def test_columns_are_read_only_and_to_columns_copies(small):
    for column in (small["depth_mm"], small["cut_id"], small.cut_index, small.success):
        with pytest.raises(ValueError, match="read-only"):
            column[0] = 1
    copy = small.to_columns()
    copy["depth_mm"][0] = -1.0
    assert small["depth_mm"][0] >= 0
    with pytest.raises(DatasetError, match="has no column 'roughness'"):
        small["roughness"]


def test_cuts_and_sessions_in_order_of_first_appearance():
    columns = small_columns()
    order = [8, 9, 0, 1, 4, 5, 10, 11, 2, 3, 6, 7]  # c2 first, rows of cuts interleaved
    ds = CutDataset({name: np.asarray(values)[order] for name, values in columns.items()})
    assert ds.cut_ids == ("c2", "c0", "c1") and ds.n_cuts == 3
    assert ds.sessions == ("robot", "human")
    assert ds.cut_index.tolist() == [0, 0, 1, 1, 2, 2, 0, 0, 1, 1, 2, 2]
    assert cut_groups(ds).tolist() == ds.cut_index.tolist()


def test_success_is_removal_without_damage(small):
    assert small.success.dtype == np.int8
    assert small.success.tolist() == [1, 1, 1, 0, 1, 1, 1, 0, 0, 0, 0, 0]


def test_select_by_mask_and_index_and_refusals(small):
    picked = small.select(small["session"] == "robot")
    assert picked.cut_ids == ("c2",) and len(picked) == 4
    assert small.select([4, 0]).cut_ids == ("c1", "c0")
    with pytest.raises(DatasetError, match="cut 'c0' has frame 0 twice: rows 1 and 2 of a selection"):
        small.select([0, 0])
    with pytest.raises(DatasetError, match="has no rows"):
        small.select(np.zeros(12, bool))
    with pytest.raises(DatasetError, match="cannot select rows of <memory>: boolean index"):
        small.select(np.ones(3, bool))
    with pytest.raises(DatasetError, match="cannot select rows of <memory>: index 12 is out"):
        small.select([12])


def test_in_memory_refusals_name_row_and_source():
    columns = small_columns()
    columns["depth_mm"] = np.array(columns["depth_mm"])
    columns["depth_mm"][1] = -0.3
    with pytest.raises(DatasetError, match=r"depth_mm in row 2 of <memory> is -0\.3; it must be >= 0 mm"):
        CutDataset(columns)
    with pytest.raises(DatasetError, match="depth_mm in row 2 of bench run 7 is"):
        CutDataset(columns, source="bench run 7")
    with pytest.raises(DatasetError, match="column 'x_mm' of <memory> has 11 values but 'cut_id' has 12"):
        CutDataset({**small_columns(), "x_mm": np.zeros(11)})
    with pytest.raises(DatasetError, match=r"has shape \(12, 2\)"):
        CutDataset({**small_columns(), "x_mm": np.zeros((12, 2))})


def test_labels_accept_booleans_and_numeric_text():
    columns = small_columns()
    columns["tool_damaging"] = np.array(TOOL_DAMAGING, bool)
    columns["material_removal"] = ["1.0" if v else "0.0" for v in MATERIAL_REMOVAL]
    ds = CutDataset(columns)
    assert ds["tool_damaging"].tolist() == TOOL_DAMAGING
    assert ds["material_removal"].tolist() == MATERIAL_REMOVAL


# --- files: round trips and atomic writes ---------------------------------------------------

def test_save_load_round_trip_is_exact(small, tmp_path):
    path = save_dataset(small, tmp_path / "runs.csv")
    assert path == tmp_path / "runs.csv"
    assert_same_columns(load_dataset(path), small)


def test_load_save_load_is_identical_and_leaves_the_input_alone(tmp_path):
    original = write_csv(tmp_path / "recorded.csv", small_columns())
    before = sha256(original)
    first = load_dataset(original)
    assert sha256(original) == before
    again = save_dataset(first, tmp_path / "again.csv")
    assert_same_columns(load_dataset(again), first)
    assert save_dataset(load_dataset(again), tmp_path / "third.csv").read_bytes() == again.read_bytes()


def test_load_reads_rows_in_any_order_and_skips_blank_lines(tmp_path):
    columns = small_columns()
    order = np.random.default_rng(3).permutation(12)
    path = write_csv(tmp_path / "shuffled.csv", {k: np.asarray(v)[order] for k, v in columns.items()})
    path.write_text(path.read_text() + "\r\n\r\n")
    assert sorted(load_dataset(path)["force_n"].tolist()) == sorted(columns["force_n"].tolist())


def test_refusals_count_lines_past_blank_lines_and_quoted_line_breaks(tmp_path):
    columns = small_columns()
    columns["species"][0] = "lime,\nsecond line"  # quoted by the writer: row 1 takes two lines
    path = write_csv(tmp_path / "gaps.csv", columns, {(3, "force_n"): "abc"})
    lines = path.read_text().split("\n")
    path.write_text("\n".join(lines[:3] + [""] + lines[3:]))  # a blank line after row 1
    with pytest.raises(DatasetError, match=r"force_n in row 3 \(line 6 of "):
        load_dataset(path)


@settings(max_examples=25, derandomize=True, deadline=None)
@given(floats=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=12, max_size=12),
       # text extras must print as themselves (control and format characters are refused: test_probe5_data.py)
       texts=st.lists(st.text(st.characters(blacklist_categories=("Cs", "Cc", "Cf", "Zl", "Zp"))), min_size=12,
                      max_size=12))
def test_extras_round_trip_any_float_and_any_text(tmp_path_factory, floats, texts):
    # an extra no rule reads (x_mm, y_mm are held to the board: nets/dataset_extras.py)
    ds = CutDataset({**small_columns(), "reading": floats, "note": ["n" + text for text in texts]})
    path = save_dataset(ds, tmp_path_factory.mktemp("rt") / "runs.csv")
    loaded = load_dataset(path)
    assert loaded["note"].tolist() == ds["note"].tolist()
    np.testing.assert_array_equal(loaded["reading"], ds["reading"])  # nan == nan here, -0.0 == 0.0
    number = ~np.isnan(ds["reading"])  # repr writes every nan as "nan", dropping its sign bit
    assert np.signbit(loaded["reading"][number]).tolist() == np.signbit(ds["reading"][number]).tolist()


class FailingWriter:
    """A csv writer that writes the header and one row, then fails like a full disk."""

    real_writer = csv.writer

    def __init__(self, file, error):
        self._writer = self.real_writer(file)
        self._error = error

    def writerow(self, row):
        self._writer.writerow(row)

    def writerows(self, rows):
        self._writer.writerow(next(iter(rows)))
        raise self._error


@pytest.mark.parametrize("error, raised", [
    (OSError(errno.ENOSPC, "No space left on device"), DatasetError),
    (KeyboardInterrupt(), KeyboardInterrupt),
])
def test_save_is_atomic(small, tmp_path, monkeypatch, error, raised):
    kept = tmp_path / "kept.csv"
    kept.write_text("old contents\n")
    monkeypatch.setattr(csv, "writer", lambda file, **kw: FailingWriter(file, error))
    with pytest.raises(raised):
        save_dataset(small, tmp_path / "new.csv")
    with pytest.raises(raised):
        save_dataset(small, kept)
    assert [p.name for p in tmp_path.iterdir()] == ["kept.csv"]  # no half file, no temporary
    assert kept.read_text() == "old contents\n"


def test_save_refuses_a_missing_directory(small, tmp_path):
    with pytest.raises(DatasetError, match="directory .*nowhere does not exist"):
        save_dataset(small, tmp_path / "nowhere" / "runs.csv")


def test_save_refuses_a_directory_as_target(small, tmp_path):
    (tmp_path / "runs.csv").mkdir()
    with pytest.raises(DatasetError, match="cannot save cut dataset"):
        save_dataset(small, tmp_path / "runs.csv")
    assert [p.name for p in tmp_path.iterdir()] == ["runs.csv"]


# --- every refusal of contract 1 -------------------------------------------------------------

REFUSALS = {  # case: (changes, message with {src} for the file)
    "non-numeric force": ({(3, "force_n"): "abc"},
                          "force_n in row 3 (line 4 of {src}) is 'abc'; it must be a number (N)"),
    # Python's float reads both as 12; a CSV cell holding them is a slip, not a number
    "NUL in a session": ({(3, "session"): "robot\x00"},
                         "session in row 3 (line 4 of {src}) is 'robot\\x00'; it must be text without control"),
    "ANSI escape in a session": ({(2, "session"): "\x1b[31mrobot"},
                                 "session in row 2 (line 3 of {src}) is '\\x1b[31mrobot'; it must be text without"),
    "underscored feed": ({(3, "feed_mm_s"): "1_2"},
                         "feed_mm_s in row 3 (line 4 of {src}) is '1_2'; it must be a number (mm/s)"),
    "fullwidth feed": ({(3, "feed_mm_s"): "\uff11\uff12"},
                       "feed_mm_s in row 3 (line 4 of {src}) is '\uff11\uff12'; it must be a number (mm/s)"),
    "nan depth": ({(2, "depth_mm"): "nan"},
                  "depth_mm in row 2 (line 3 of {src}) is nan; it must be a finite number (mm)"),
    "inf width": ({(5, "width_mm"): "inf"},
                  "width_mm in row 5 (line 6 of {src}) is inf; it must be a finite number (mm)"),
    "-inf force": ({(1, "force_n"): "-inf"}, "force_n in row 1 (line 2 of {src}) is -inf; it must be a finite"),
    "negative depth": ({(5, "depth_mm"): "-0.3"},
                       "depth_mm in row 5 (line 6 of {src}) is -0.3; it must be >= 0 mm"),
    "negative feed": ({(7, "feed_mm_s"): "-3.0"},
                      "feed_mm_s in row 7 (line 8 of {src}) is -3.0; it must be in [0.1, 7000] mm/s"),
    "zero feed": ({(7, "feed_mm_s"): "0"},
                  "feed_mm_s in row 7 (line 8 of {src}) is 0.0; it must be in [0.1, 7000] mm/s"),
    # probe 9, S1: held to the feeds a plan may hold, one range (nets.frame_limits)
    "feed past v7000": ({(3, "feed_mm_s"): "1e9"}, "feed_mm_s in row 3 (line 4 of {src}) is 1000000000.0; it must be "
                        "in [0.1, 7000] mm/s (the feeds a plan may hold, from RAPID's 0.1 mm/s step"),
    "feed under 0.1": ({(3, "feed_mm_s"): "1e-300"},
                       "feed_mm_s in row 3 (line 4 of {src}) is 1e-300; it must be in [0.1, 7000] mm/s"),
    "negative force": ({(2, "force_n"): "-1"}, "force_n in row 2 (line 3 of {src}) is -1.0; it must be in [0, 50000] N"),
    "negative length": ({(4, "length_mm"): "-79"},
                        "length_mm in row 4 (line 5 of {src}) is -79.0; it must be >= 0 mm"),
    "negative target length": ({(4, "target_length_mm"): "-80"},
                               "target_length_mm in row 4 (line 5 of {src}) is -80.0; it must be >= 0 mm"),
    "negative s": ({(1, "s_mm"): "-1"}, "s_mm in row 1 (line 2 of {src}) is -1.0; it must be >= 0 mm"),
    "tool angle 95": ({(6, "tool_angle_deg"): "95"},
                      "tool_angle_deg in row 6 (line 7 of {src}) is 95.0; it must be in [0, 90] deg"),
    "grain angle -5": ({(6, "grain_angle_deg"): "-5"},
                       "grain_angle_deg in row 6 (line 7 of {src}) is -5.0; it must be in [0, 180] deg"),
    "grain angle 190": ({(9, "grain_angle_deg"): "190"},
                        "grain_angle_deg in row 9 (line 10 of {src}) is 190.0; it must be in [0, 180] deg"),
    "frame 2.5": ({(3, "frame"): "2.5"},
                  "frame in row 3 (line 4 of {src}) is 2.5; it must be a non-negative integer"),
    "frame -1": ({(1, "frame"): "-1"},
                 "frame in row 1 (line 2 of {src}) is -1.0; it must be a non-negative integer"),
    "frame text": ({(1, "frame"): "first"},
                   "frame in row 1 (line 2 of {src}) is 'first'; it must be a non-negative integer"),
    "label 2": ({(2, "tool_damaging"): "2"},
                "tool_damaging in row 2 (line 3 of {src}) is 2.0; it must be 0 or 1"),
    "label yes": ({(8, "material_removal"): "yes"},
                  "material_removal in row 8 (line 9 of {src}) is 'yes'; it must be 0 or 1"),
    "label 0.5": ({(8, "material_removal"): "0.5"},
                  "material_removal in row 8 (line 9 of {src}) is 0.5; it must be 0 or 1"),
    "empty cut_id": ({(2, "cut_id"): ""}, "cut_id in row 2 (line 3 of {src}) is ''; it must be non-empty text"),
    "blank session": ({(10, "session"): "  "},
                      "session in row 10 (line 11 of {src}) is '  '; it must be non-empty text"),
    "duplicate frame": ({(4, "frame"): "1"},
                        "cut 'c0' has frame 1 twice: rows 2 and 4 (lines 3 and 5 of {src}); each "
                        "(cut_id, frame) pair must appear once"),
    "target length differs": ({(6, "target_length_mm"): "61"},
                              "target_length_mm of cut 'c1' is 60.0 in row 5 but 61.0 in row 6 "
                              "(lines 6 and 7 of {src}); it must be the same on every row of a cut"),
    "length differs": ({(12, "length_mm"): "41.0"},
                       "length_mm of cut 'c2' is 40.5 in row 9 but 41.0 in row 12 (lines 10 and 13 "
                       "of {src}); it must be the same on every row of a cut"),
    "s falls": ({(3, "s_mm"): "2.0"},
                "s_mm of cut 'c0' does not increase with frame: frame 2 (row 3) has 2.0 after frame 1 "
                "(row 2) with 2.5 (lines 4 and 3 of {src}); it must strictly increase along a cut"),
    "s repeats": ({(11, "s_mm"): "2.5"},
                  "s_mm of cut 'c2' does not increase with frame: frame 2 (row 11) has 2.5 after "
                  "frame 1 (row 10) with 2.5"),
}


@pytest.mark.parametrize("changes, message", REFUSALS.values(), ids=REFUSALS.keys())
def test_each_refusal_names_column_row_and_value(tmp_path, changes, message):
    path = write_csv(tmp_path / "runs.csv", small_columns(), changes)
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert message.format(src=path) in str(refused.value)
    assert "more row" not in str(refused.value)


def test_a_change_within_the_per_cut_tolerance_is_accepted(tmp_path):
    nearly = repr(40.5 * (1 + TOLERANCES.cut_constant_rel / 10))
    path = write_csv(tmp_path / "runs.csv", small_columns(), {(12, "length_mm"): nearly})
    assert load_dataset(path)["length_mm"][11] == float(nearly)


def test_missing_columns_are_all_named(tmp_path):
    path = write_csv(tmp_path / "runs.csv", small_columns(), drop=("feed_mm_s",))
    with pytest.raises(DatasetError, match=r"runs\.csv is missing column 'feed_mm_s' \(contract 1 "
                                           r"needs: cut_id, frame, session, s_mm, "):
        load_dataset(path)
    path = write_csv(tmp_path / "runs.csv", small_columns(), drop=("frame", "depth_mm"))
    with pytest.raises(DatasetError, match="is missing columns 'frame', 'depth_mm'"):
        load_dataset(path)


def test_further_rows_breaking_the_same_rule_are_counted(tmp_path):
    changes = {(2, "feed_mm_s"): "-1", (5, "feed_mm_s"): "-2", (9, "feed_mm_s"): "0"}
    path = write_csv(tmp_path / "runs.csv", small_columns(), changes)
    with pytest.raises(DatasetError, match=r"feed_mm_s in row 2 \(line 3 of .*runs\.csv\) is -1\.0; "
                                           r"it must be in \[0\.1, 7000\] mm/s \(the feeds a plan may hold, [^)]*\) "
                                           r"\(2 more rows break this rule\)$"):
        load_dataset(path)
    path = write_csv(tmp_path / "runs.csv", small_columns(), {(2, "s_mm"): "9", (6, "s_mm"): "9"})
    with pytest.raises(DatasetError, match=r"frame 2 \(row 3\) has 5\.0 after frame 1 \(row 2\) "
                                           r"with 9\.0.*\(1 more row breaks this rule\)$"):
        load_dataset(path)


def test_wrong_field_count(tmp_path):
    path = write_csv(tmp_path / "runs.csv", small_columns())
    lines = path.read_text().splitlines()
    lines[5] = lines[5].rsplit(",", 1)[0]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DatasetError, match=r"row 5 \(line 6 of .*runs\.csv\) has 16 fields but the "
                                           r"header has 17"):
        load_dataset(path)


def test_empty_and_header_only_files(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_bytes(b"")
    with pytest.raises(DatasetError, match=r"empty\.csv is empty"):
        load_dataset(empty)
    header_only = tmp_path / "header.csv"
    header_only.write_text(",".join(CONTRACT_COLUMNS) + "\n\n")
    with pytest.raises(DatasetError, match=r"header\.csv has no rows"):
        load_dataset(header_only)


def test_unreadable_files_name_the_path(tmp_path):
    with pytest.raises(DatasetError, match=r"cut dataset .*absent\.csv does not exist"):
        load_dataset(tmp_path / "absent.csv")
    with pytest.raises(DatasetError, match=r"is a directory"):
        load_dataset(tmp_path)
    latin1 = tmp_path / "latin1.csv"
    latin1.write_bytes(",".join(CONTRACT_COLUMNS).encode() + "\nc\xe9".encode("latin-1"))
    with pytest.raises(DatasetError, match=r"latin1\.csv is not UTF-8 text"):
        load_dataset(latin1)
    repeated = tmp_path / "repeated.csv"
    repeated.write_text(",".join(CONTRACT_COLUMNS + ("depth_mm",)) + "\n")
    with pytest.raises(DatasetError, match="names column 'depth_mm' more than once"):
        load_dataset(repeated)


# --- concat ----------------------------------------------------------------------------------

def test_concat_refuses_a_cut_id_in_two_datasets(small):
    other = small.select(small["cut_id"] == "c1")
    with pytest.raises(DatasetError, match=r"cut 'c1' is in dataset 1 \(<memory>\) and in dataset 2 "
                                           r"\(a selection of <memory>\)"):
        CutDataset.concat([small, other])


def test_concat_fills_extras_that_some_datasets_lack(small):
    columns = small_columns(seed=1)
    columns["cut_id"] = [cut.replace("c", "d") for cut in columns["cut_id"]]
    del columns["species"], columns["x_mm"]
    other = CutDataset({**columns, "roughness": np.linspace(0.0, 1.0, 12), "board": ["b7"] * 12})
    both = CutDataset.concat([small, other])
    assert both.column_names == CONTRACT_COLUMNS + ("species", "x_mm", "roughness", "board")
    assert both.cut_ids == ("c0", "c1", "c2", "d0", "d1", "d2") and len(both) == 24
    assert both["species"].tolist()[10:14] == ["oak, quarter-sawn", "oak, quarter-sawn", "", ""]
    assert np.isnan(both["x_mm"][12:]).all() and np.isnan(both["roughness"][:12]).all()
    assert both["board"].tolist() == [""] * 12 + ["b7"] * 12
    assert both["force_n"].tolist() == small["force_n"].tolist() + other["force_n"].tolist()


# --- grouped k-fold ------------------------------------------------------------------------

def twenty_cuts():
    columns = small_columns()
    parts = []
    for k in range(7):  # 21 cuts, of which one is dropped below
        part = dict(columns)
        part["cut_id"] = [f"{cut}-{k}" for cut in columns["cut_id"]]
        parts.append(CutDataset(part))
    ds = CutDataset.concat(parts)
    return ds.select(ds["cut_id"] != "c2-6")


def test_grouped_kfold_keeps_each_cut_in_one_fold():
    ds = twenty_cuts()
    assert ds.n_cuts == 20
    folds = grouped_kfold(ds, n_folds=5, seed=0)
    assert len(folds) == 5
    tests = np.concatenate([test for _, test in folds])
    assert sorted(tests.tolist()) == list(range(len(ds)))  # every row in exactly one test fold
    cut_id = ds["cut_id"]
    for train, test in folds:
        assert sorted(np.r_[train, test].tolist()) == list(range(len(ds)))
        assert not set(cut_id[train]) & set(cut_id[test])
        assert len(set(cut_id[test])) == 4


def test_grouped_kfold_is_seeded():
    ds = twenty_cuts()
    same = [grouped_kfold(ds, 5, seed=7), grouped_kfold(ds, 5, seed=7)]
    assert all(np.array_equal(a[1], b[1]) for a, b in zip(*same))
    other = grouped_kfold(ds, 5, seed=8)
    assert not all(np.array_equal(a[1], b[1]) for a, b in zip(same[0], other))


def test_grouped_kfold_refuses_bad_fold_counts(small):
    with pytest.raises(DatasetError, match="n_folds is 4 but <memory> has only 3 cuts"):
        grouped_kfold(small, n_folds=4)
    with pytest.raises(DatasetError, match="n_folds is 1; it must be an integer >= 2"):
        grouped_kfold(small, n_folds=1)
    with pytest.raises(DatasetError, match="n_folds is 2.5"):
        grouped_kfold(small, n_folds=2.5)


def test_cut_groups_work_with_cross_validate():
    ds = twenty_cuts()
    X = np.column_stack([ds[name] for name in ("tool_angle_deg", "feed_mm_s")])
    scores = cross_validate(DummyRegressor(), X, ds["depth_mm"], groups=cut_groups(ds),
                            cv=GroupKFold(n_splits=5))
    assert len(scores["test_score"]) == 5


# --- summary ---------------------------------------------------------------------------------

def test_summary_counts_and_rates(small):
    s = small.summary()
    assert (s.n_rows, s.n_cuts, s.extra_columns) == (12, 3, ("species", "x_mm"))
    # frames: 1 of 12 damages; 7 of 12 remove; 6 remove without damage (3 of c0, 3 of c1)
    assert (s.per_frame.tool_damaging, s.per_frame.material_removal, s.per_frame.success) == (
        1 / 12, 7 / 12, 6 / 12)
    # cuts: c1 damages; c0 and c1 remove; only c0 succeeds
    assert (s.per_cut.tool_damaging, s.per_cut.material_removal, s.per_cut.success) == (
        1 / 3, 2 / 3, 1 / 3)
    human, robot = s.sessions
    assert (human.name, human.n_cuts, human.n_rows) == ("human", 2, 8)
    assert (human.per_frame.tool_damaging, human.per_frame.material_removal,
            human.per_frame.success) == (1 / 8, 7 / 8, 6 / 8)
    assert (human.per_cut.tool_damaging, human.per_cut.material_removal,
            human.per_cut.success) == (1 / 2, 1.0, 1 / 2)
    assert (robot.name, robot.n_cuts, robot.n_rows) == ("robot", 1, 4)
    assert (robot.per_cut.material_removal, robot.per_frame.success) == (0.0, 0.0)


def test_summary_column_ranges(small):
    stats = {c.name: c for c in small.summary().columns}
    assert set(stats) == set(nets.dataset.INPUT_COLUMNS + nets.dataset.OUTCOME_COLUMNS)
    angle = stats["tool_angle_deg"]
    assert (angle.unit, angle.minimum, angle.mean, angle.maximum) == ("deg", 10.0, 25.0, 40.0)
    assert stats["feed_mm_s"].minimum == 1 / 3
    # per-cut columns count each cut once: dropping frames of c0 leaves the mean of 80, 60, 40
    shorter = small.select(np.r_[0, 4:12]).summary()
    length = {c.name: c for c in shorter.columns}["target_length_mm"]
    assert (length.minimum, length.mean, length.maximum) == (40.0, 60.0, 80.0)


def test_summary_text_names_sessions_and_columns(small):
    text = small.summary().to_text()
    assert "human" in text and "robot" in text and "depth_mm" in text
    assert "12 frames in 3 cuts, 2 sessions" in text
    assert len(text.splitlines()) < 40
