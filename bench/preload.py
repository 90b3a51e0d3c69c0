"""The forkserver's preload (executors.start_forkserver): importing this module warms the process every local
worker is forked from (worker.preload), so that no worker imports, loads kernels or calibrates on its own."""
from roverbench.bench import worker

worker.preload()
