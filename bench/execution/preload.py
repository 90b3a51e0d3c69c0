"""The forkserver's preload (executors.start_forkserver): importing this module warms the process every local
worker is forked from (worker.preload), so that no worker imports, loads kernels or calibrates on its own.

It ignores Ctrl-C (the forkserver does afterwards) and first takes the client's sys.path, which the client
passes in PRELOAD_PATH: Python 3.11's forkserver applies it to the forked workers only, not to its preload."""
import json
import os
import signal
import sys

PRELOAD_PATH = "ROVERBENCH_PRELOAD_PATH"
PRELOAD_LIMIT = 60.0        # s; past it the workers start cold (executors.STARTUP_LIMIT is 120 s)

signal.signal(signal.SIGINT, signal.SIG_IGN)
if PRELOAD_PATH in os.environ:
    sys.path[:] = json.loads(os.environ[PRELOAD_PATH])

from roverbench.bench.execution import worker  # noqa: E402 - after the client's sys.path

worker.preload(PRELOAD_LIMIT)
