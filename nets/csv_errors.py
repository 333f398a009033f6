"""Why a CSV file could not be read, said once for every reader in ``nets``."""

import contextlib
import csv


@contextlib.contextmanager
def refused_as(error_class, what: str, source: str):
    """Turn the file system's and the csv module's failures into ``error_class`` naming ``what`` and ``source``.

    Examples
    --------
    >>> from nets.errors import NetsError
    >>> with refused_as(NetsError, "force log", "missing.csv"):
    ...     open("/nonexistent/missing.csv")
    Traceback (most recent call last):
    ...
    nets.errors.NetsError: force log missing.csv does not exist
    """
    try:
        yield
    except FileNotFoundError:
        raise error_class(f"{what} {source} does not exist") from None
    except IsADirectoryError:
        raise error_class(f"{what} {source} is a directory, not a CSV file") from None
    except UnicodeDecodeError as error:
        raise error_class(f"{what} {source} is not UTF-8 text ({error.reason})") from None
    except csv.Error as error:
        raise error_class(f"{what} {source} is not readable CSV: {error}") from None
    except OSError as error:
        raise error_class(f"cannot read {what} {source}: {error.strerror}") from None
