"""The one line ``carve`` prints when it refuses an input, for the tests of hostile inputs."""

from planner.cli import main


def refusal(argv, capsys, quiet: bool = True) -> str:
    """The one line ``carve`` prints on refusing ``argv`` (exit 1); ``quiet``: and nothing on stdout."""
    assert main([str(a) for a in argv]) == 1
    captured = capsys.readouterr()
    assert len(captured.err.splitlines()) == 1, captured.err
    if quiet:
        assert captured.out == "", captured.out
    return captured.err.strip()


def with_options(arguments, change) -> list:
    """``arguments`` with each option of ``change`` put in place of its earlier value: ``carve`` refuses an
    option given twice, so a test that varies one option of a base command line replaces it.

    >>> with_options(["in.csv", "--force", "f.csv", "--board-origin-mm", "1", "-2", "3", "--grain-deg=0"],
    ...              ["--board-origin-mm", "4", "5", "6", "--grain-deg", "90"])
    ['in.csv', '--force', 'f.csv', '--board-origin-mm', '4', '5', '6', '--grain-deg', '90']
    """
    arguments, change = [str(a) for a in arguments], [str(a) for a in change]
    options = {word.split("=")[0] for word in change if word.startswith("--")}
    kept, skipping = [], False
    for word in arguments:
        if word.startswith("--"):
            skipping = word.split("=")[0] in options and "=" not in word
            if word.split("=")[0] in options:
                continue
        elif skipping:
            continue
        kept.append(word)
    return kept + change
