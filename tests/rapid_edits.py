"""What the check-rapid rule tests share: check an edited module, find a line, edit one place of it."""

from planner.rapid.checker import check_rapid


def report_on(text: str, tmp_path, plan=None, **options):
    """``check_rapid`` of ``text`` written as ``probe.mod`` in ``tmp_path``."""
    path = tmp_path / "probe.mod"
    path.write_text(text, encoding="utf-8")
    return check_rapid(path, plan=plan, **options)


def line_of(text: str, needle: str) -> int:
    return text[:text.index(needle)].count("\n") + 1


def replaced_once(old: str, new: str, text: str) -> str:
    """``text`` with its first ``old`` made ``new``; ``old`` must be there."""
    assert old in text, old
    return text.replace(old, new, 1)
