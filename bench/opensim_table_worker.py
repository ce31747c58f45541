"""OpenSim 4.6 reads tables brachium wrote (round-trip oracle), run in its own process.

    python bench/opensim_table_worker.py FILE out.npz

A ``.sto``/``.mot`` is read as ``opensim.TimeSeriesTable``, a ``.trc`` through
``TRCFileAdapter``; out.npz holds ``time``, ``labels`` and ``data`` (frames first; for a
``.trc`` (frames, markers, 3) in the file's units) and ``in_degrees`` where the table says.
"""

import sys

import numpy as np
import opensim as osim


def main(path, out_path):
    osim.Logger.setLevelString("error")
    if path.endswith(".trc"):
        table = osim.TimeSeriesTableVec3(path)
        data = np.array([[list(table.getDependentColumnAtIndex(j)[i].to_numpy())
                          for j in range(table.getNumColumns())]
                         for i in range(table.getNumRows())])
        extra = {}
    else:
        table = osim.TimeSeriesTable(path)
        data = table.getMatrix().to_numpy()
        keys = list(table.getTableMetaDataKeys())
        extra = {"in_degrees": table.getTableMetaDataAsString("inDegrees")
                 if "inDegrees" in keys else ""}
    np.savez(out_path, time=np.array(table.getIndependentColumn()),
             labels=np.array(list(table.getColumnLabels())), data=data, **extra)


if __name__ == "__main__":
    main(*sys.argv[1:])
