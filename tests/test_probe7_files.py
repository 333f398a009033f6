"""The seventh outside probe's target files and dataset CSVs: what was read without a word, or refused in
the wrong words, is refused in one line naming the value, where it is and the rule, and nothing is written."""

import numpy as np
import pytest
from PIL import Image

from targets.errors import TargetError
from targets.io import load_target


def _refusal(path, **options):
    with pytest.raises(TargetError) as refused:
        load_target(path, **options)
    message = str(refused.value)
    assert "\n" not in message
    return message


# --- PNG -------------------------------------------------------------------------------------------------------

def test_a_png_with_bytes_after_iend_is_refused_naming_their_count(tmp_path):
    path = tmp_path / "t.png"
    Image.fromarray(np.full((4, 5), 128, dtype=np.uint8)).save(path)
    assert load_target(path, pixel_mm=2.0, depth_mm=3.0).shape == (4, 5)
    path.write_bytes(path.read_bytes() + b"x" * 700)
    assert _refusal(path, pixel_mm=2.0, depth_mm=3.0).startswith(
        f"{path} holds 700 byte(s) after its IEND chunk; a PNG file ends at IEND")
