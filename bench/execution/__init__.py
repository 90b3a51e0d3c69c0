"""Where cells run: the local forked-worker pool, the Dask cluster, the worker side both share,
and the environment a worker must match (fingerprint, memory limit, calibration)."""
