"""Probe 15: a cut dataset's widths or carved lengths in metres, its text cells of any length, and
``carve import-recording --session`` checked only after the import, and blamed on the take."""

import numpy as np
import pytest

from dataset_edits import changed, human_columns, written

from cli_refusal import refusal, with_options
from nets.dataset_cells import MAX_NAME_CHARACTERS
from nets.dataset_units import LENGTH_OVER_SPAN, MIN_REMOVED_FRAMES, NARROWEST_GROOVE_MM
from nets.errors import DatasetError, RecordingError
from nets.recordings.importer import ImportSettings, import_recording
from nets.workshop.sessions import record_session
from nets.workshop.species import SPECIES
from nets.workshop.workshop import Workshop
from planner.plan_fields import MAX_CUT_ID_CHARACTERS
from robot_model.gouge import MAX_WIDTH_MM, MIN_WIDTH_MM, Gouge
from robot_model.tolerances import TOLERANCES
from test_recordings_cli import SAMPLE, sample_arguments


@pytest.fixture(scope="module")
def human():
    """The probe's base.csv: three human cuts of the default gouge, 60 frames all labelled removed."""
    return human_columns()



def test_every_width_in_metres_is_refused_naming_the_unit(human, tmp_path, capsys):
    path = written(human, tmp_path / "width_m.csv", "width_mm", human["width_mm"] / 1000)
    assert refusal(["dataset", path], capsys) == (
        f"carve dataset: every width_mm of {path} on its 60 frames labelled material_removal 1 is under 0.2 (at most "
        f"{human['width_mm'].max() / 1000:.4g}); a groove at least 0.2 mm deep is never narrower than a scan "
        "resolves: are they metres? give millimetres")


def test_a_few_narrow_frames_or_one_wide_one_are_no_file_in_metres(human):
    n = len(human["cut_id"])
    narrow = np.full(n, NARROWEST_GROOVE_MM / 2)
    removal = np.zeros(n, dtype=np.int8)
    removal[:MIN_REMOVED_FRAMES - 1] = 1
    changed(human, width_mm=narrow, material_removal=removal, tool_damaging=np.zeros(n, dtype=np.int8),
            depth_mm=np.where(removal == 1, human["depth_mm"], 0.0))
    narrow[5] = NARROWEST_GROOVE_MM   # one frame as wide as the scan resolves
    changed(human, width_mm=narrow)
    narrow[5] = NARROWEST_GROOVE_MM / 2
    with pytest.raises(DatasetError, match="are they metres"):
        changed(human, width_mm=narrow)


def test_the_width_bound_lies_between_a_metre_groove_and_the_narrowest_gouges_cut():
    narrowest = Gouge.of_size(MIN_WIDTH_MM, MIN_WIDTH_MM / 2)
    assert narrowest.width_at_depth(TOLERANCES.removal_depth_mm) > 3 * NARROWEST_GROOVE_MM
    assert 2 * MAX_WIDTH_MM / 1000 <= NARROWEST_GROOVE_MM   # a groove twice the widest gouge, in metres


def test_every_carved_length_in_metres_is_refused_naming_the_unit(human, tmp_path, capsys):
    path = written(human, tmp_path / "length_m.csv", "length_mm", human["length_mm"] / 1000)
    message = refusal(["dataset", path], capsys)
    assert message.startswith(f"carve dataset: every cut of {path} with material removed carved a length_mm under "
                              "0.1 times the distance between its first and last frame labelled material_removal 1 "
                              "(at most 0.00")
    assert message.endswith("mm); the groove runs under all of them: are they metres? give millimetres")


def test_one_cut_carved_as_long_as_its_frames_is_no_file_in_metres(human):
    length = human["length_mm"] / 1000
    last = human["cut_id"] == human["cut_id"][-1]
    span = np.ptp(human["s_mm"][last])
    length[last] = LENGTH_OVER_SPAN * span * 1.001
    changed(human, length_mm=length)
    length[last] = LENGTH_OVER_SPAN * span * 0.999
    with pytest.raises(DatasetError, match=r"\(at most 0.0999 times: cut 'human-0003', "):
        changed(human, length_mm=length)


@pytest.mark.parametrize("species", sorted(SPECIES))
def test_the_workshops_sessions_pass_on_a_narrow_and_the_default_gouge(species):
    for gouge in (Gouge.of_size(3.0, 1.5), Gouge.of_size(20.0, 10.0)):
        workshop = Workshop(species=species, gouge=gouge, seed=1)
        human = record_session("human", workshop, n_cuts=12, seed=1)
        robot_only = record_session("robot-only", workshop, n_cuts=40, seed=1)
        assert human.n_cuts == 12 and robot_only.n_cuts == 40


def test_a_dataset_and_a_plan_bound_cut_ids_alike():
    assert MAX_NAME_CHARACTERS == MAX_CUT_ID_CHARACTERS


@pytest.mark.parametrize("column", ["cut_id", "session"])
def test_a_cut_id_or_session_past_the_bound_is_refused_shortened(human, tmp_path, capsys, column):
    text = human[column].astype(object)
    rows = human["cut_id"] == human["cut_id"][4]   # a whole cut, so that no per-cut rule speaks first
    text[rows] = "x" * MAX_NAME_CHARACTERS
    changed(human, **{column: text})
    text[rows] = "x" * 5000
    path = written(human, tmp_path / "long.csv", column, text)
    first = int(np.flatnonzero(rows)[0])
    assert refusal(["dataset", path], capsys) == (
        f"carve dataset: {column} in row {first + 1} (line {first + 2} of {path}) is 'xxxxxxxxxxxx'...'xxxx' (5000 "
        f"characters); it must be a name of at most 100 characters ({rows.sum() - 1} more rows break this rule)")


@pytest.mark.parametrize("column", ["species", "tool", "board"])
def test_a_long_extra_text_cell_is_shown_shortened(human, column):
    text = human[column].astype(str).astype(object)
    text[4] = "x" * 5000
    with pytest.raises(DatasetError) as refused:
        changed(human, **{column: text})
    assert "'xxxxxxxxxxxx'...'xxxx' (5000 characters)" in str(refused.value) and len(str(refused.value)) < 400


def test_a_long_numeric_cell_that_is_no_number_is_shown_shortened(human):
    force = human["force_n"].astype(str).astype(object)
    force[2] = "n" * 5000
    with pytest.raises(DatasetError, match=r"^force_n in row 3 of <memory> is 'nnnnnnnnnnnn'...'nnnn' \(5000 "
                                           r"characters\); it must be a number \(N\)$"):
        changed(human, force_n=force)


@pytest.mark.parametrize("session, rule", [
    ("s" * 5000, "a name of at most 100 characters"),
    ("a\x1b", "text without control or format characters (NUL, line breaks, tabs, escapes, direction overrides)"),
    (" recorded", "text without leading or trailing spaces"),
    ("", "non-empty text"),
])
def test_import_recording_refuses_a_bad_session_before_the_import_naming_the_option(tmp_path, capsys, session, rule):
    arguments = with_options(sample_arguments(scan=False), ["--out", tmp_path / "rows.csv", "--session", session])
    arguments[0] = tmp_path / "no-such-take.csv"   # refused for the session, before the take is read
    error = refusal(["import-recording", *arguments], capsys)
    assert error.startswith("carve import-recording: session (--session) is ") and len(error) < 300
    assert error.endswith(f"; it must be {rule}: it is the session column of every row")
    assert not (tmp_path / "rows.csv").exists()


def test_the_importer_refuses_a_bad_session_before_reading_the_take(tmp_path):
    missing = tmp_path / "no-such-take.csv"   # the session is refused first, though the take is missing
    with pytest.raises(RecordingError, match=r"^session \(--session\) is 'a\\x1b'; it must be text without control"):
        import_recording(missing, SAMPLE / "force.csv", tip_mm=(0, 0, 0), settings=ImportSettings(session="a\x1b"))
    with pytest.raises(RecordingError, match=r"^cut_id_prefix 'p{95}' makes cut ids 'p{95}-001' and on, of up to 103 "
                                             r"characters; a cut id must be a name of at most 100 characters$"):
        import_recording(missing, SAMPLE / "force.csv", tip_mm=(0, 0, 0),
                         settings=ImportSettings(cut_id_prefix="p" * 95))
    long_take = tmp_path / f"{'t' * 93}.csv"
    with pytest.raises(RecordingError, match=r"^the name of the take .* makes cut ids .*: rename the take$"):
        import_recording(long_take, SAMPLE / "force.csv", tip_mm=(0, 0, 0))
    with pytest.raises(RecordingError, match="does not exist"):   # a prefix as long as it may be is taken
        import_recording(tmp_path / f"{'t' * 92}.csv", SAMPLE / "force.csv", tip_mm=(0, 0, 0))
