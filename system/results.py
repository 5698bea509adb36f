"""Results: a CSV file streamed while the run goes, and a numpy structured array.

The CSV has a header `time,<instance>.<variable>,...` and one row per
communication point, every value printed with 17 significant digits (exact
round trip of a double), so `fmpy.util.read_csv` reads it back bit for bit.
Booleans and Integers are written as numbers.
"""
import numpy as np


class ResultWriter:
    """Append blocks of rows to `path`, flushing after each block so a crash loses nothing written."""

    def __init__(self, path, columns):
        self.path = path
        self.file = open(path, "w", newline="")
        self.file.write(",".join(columns) + "\n")
        self.file.flush()

    def write(self, block):
        np.savetxt(self.file, block, delimiter=",", fmt="%.17g")
        self.file.flush()

    def close(self):
        self.file.close()


def structured(data, columns):
    """Rows (n, len(columns)) of float64 as a structured array with one named field per column."""
    array = np.empty(len(data), dtype=[(name, np.float64) for name in columns])
    for i, name in enumerate(columns):
        array[name] = data[:, i]
    return array
