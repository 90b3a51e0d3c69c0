"""The per-cell memory limit: sizes, the default share, the address-space cap, and a plugin that allocates past it."""
import io
import os
import resource

import pytest

from roverbench.bench.execution import memory
from roverbench.bench.grid import config as config_lib
from roverbench.bench.run import run
from support.harness import runs
from support.hostile import grid_config

GOOD = 'n = [3]\nsolvers = ["sqp"]\n[[problems]]\nsource = "gaussian"\n'


@pytest.mark.parametrize("text, nbytes", [("2GiB", 2 * 2**30), ("512 MiB", 512 * 2**20), ("1.5GB", 1_500_000_000),
                                          ("64mib", 64 * 2**20), (2**30, 2**30)])
def test_sizes_parse_to_bytes(text, nbytes):
    assert memory.parse(text) == nbytes


@pytest.mark.parametrize("value", ['"lots"', '"2 GiB GiB"', '"1MiB"', "-5", '"3 parsecs"', "true"])
def test_a_bad_memory_key_is_one_error_naming_it(value):
    with pytest.raises(config_lib.ConfigError) as error:
        config_lib.parse(f"memory = {value}\n" + GOOD)
    assert str(error.value).startswith("config key 'memory': ") and "\n" not in str(error.value)


def test_without_the_key_each_worker_takes_a_share_of_its_machine():
    assert config_lib.parse(GOOD).memory is None and config_lib.parse('memory = "2GiB"\n' + GOOD).memory == 2**31
    machine = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert memory.resolve(None) == memory.default() <= 0.8 * machine / os.cpu_count() + 1
    assert memory.resolve(2**31) == 2**31


def test_the_cap_fails_an_allocation_inside_the_block_and_is_lifted_after():
    before = resource.getrlimit(resource.RLIMIT_AS)
    with memory.limit(256 * 2**20):
        with memory.limit(2**40):                   # a nested block shares the first cap
            with pytest.raises(MemoryError):
                bytearray(512 * 2**20)
        small = bytearray(16 * 2**20)
    assert resource.getrlimit(resource.RLIMIT_AS) == before
    assert len(bytearray(512 * 2**20)) == 512 * 2**20 and len(small) == 16 * 2**20


def test_a_cell_past_its_memory_limit_is_an_error_row_its_worker_replaced_and_the_grid_goes_on(tmp_path, hostile):
    # one worker, cells longest first: slowstart (n=4), hog (n=4), slowstart (n=3), hog (n=3)
    config = grid_config(tmp_path / "hog.toml", ["t-slowstart[seconds=0.0]", "t-hog"], n=[3, 4], memory="256MiB")
    run(config, out=tmp_path / "store", workers=1, stream=io.StringIO(), out_stream=io.StringIO())
    rows = runs(tmp_path / "store").sort_values("n", ascending=False)
    hog, slow = rows[rows.solver == "t-hog"], rows[rows.solver != "t-hog"]
    assert len(rows) == 4 and (hog.status == "error").all() and (slow.status == "converged").all()
    assert hog.message.str.startswith("memory limit: the cell exceeded its 256 MiB memory limit (MemoryError").all()
    assert hog.mission_time.isna().all()
    assert slow.message.nunique() == 2              # "pid P": the cell after the hog ran in a fresh worker
