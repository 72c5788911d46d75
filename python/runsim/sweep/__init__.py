"""The experiment engine: trials on dask.distributed, rows into a Parquet table (docs/sweeps.md).

* :mod:`.trial`  a trial's identity (hash of function, config, seed), code version, the guarded
  call on a worker (forked child: exceptions, crashes and timeouts become rows);
* :mod:`.store`  the folder of Parquet parts, resume, the consolidated table;
* :mod:`.engine` the cluster (LocalCluster or ``--scheduler``), stages, progress, Ctrl-C;
* :mod:`.design` sweep files: base job and config, grid and random designs;
* :mod:`.jobs`   the built-in trial functions and ``runsim sweep``.

Importing this package imports neither dask nor pyarrow (the modules do, when used).
"""

__all__ = ["trial", "store", "engine", "design", "jobs"]
