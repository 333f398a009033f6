"""Cut datasets edited as hostile files are, for the tests of the dataset rules: the workshop's human session as
columns, and those columns written with one column's cells replaced by any text."""

import numpy as np

from nets.dataset import CutDataset, save_dataset
from nets.workshop.sessions import record_session
from nets.workshop.workshop import Workshop


def human_columns() -> dict:
    """The probes' base.csv as columns: three human cuts of the default gouge (gouge-9-20), seed 0."""
    data = record_session("human", Workshop(seed=0), n_cuts=3, seed=0)
    return {name: np.array(data[name]) for name in data.column_names}


def changed(columns, **new) -> CutDataset:
    return CutDataset({**columns, **new})


def written(columns, path, name, cells):
    """The dataset ``columns`` saved to ``path`` with the cells of column ``name`` replaced by ``cells`` as text,
    which the dataset itself would refuse to hold."""
    save_dataset(CutDataset(columns), path)
    header, *rows = [line.split(",") for line in path.read_text().splitlines()]
    for row, cell in zip(rows, cells):
        row[header.index(name)] = str(cell)
    path.write_text("".join(",".join(row) + "\n" for row in [header] + rows))
    return path
