"""Read sievedem's outputs into numpy arrays with their units (numpy and h5py only).

    import sievedem
    run = sievedem.load_run("out/thesis-sieve")        # a run's folder (or its run.h5)
    run.series["time"], run.series.units["time"]      # -> array, "s"
    run.profiles["solid_fraction"]                    # (outputs, zones)
    run.passages["time"], run.snapshots[-1]["position"]
    sweep = sievedem.load_sweep("out/my-sweep")       # a sweep's folder (index.h5 / index.csv)
    sweep.table["flow_rate"], sweep.table.units["flow_rate"], sweep.case_dirs

Every unit comes from the files themselves (the HDF5 `unit`/`units` attributes, the CSV headers'
"name [unit]"); a column whose file states no unit has the unit None.
"""
from .tables import Table, read_csv_table
from .run import LoadError, Run, Snapshot, load_run
from .sweep import Sweep, load_sweep

__all__ = ["LoadError", "Run", "Snapshot", "Sweep", "Table", "load_run", "load_sweep", "read_csv_table"]
